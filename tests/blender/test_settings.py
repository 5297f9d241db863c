"""The settings as a user meets them, on Blender's startup scene (not a demo): every effect's
sub-panel, in the N-panel and the Properties editor, shows every one of its settings (the on/off
one in its header) and only where it applies; and a keyframed effect setting animates F12 and
animation renders, one path after another in one process."""

from __future__ import annotations

from types import SimpleNamespace

import bpy
import numpy as np
import pytest
from helpers.renders import load_exr, render_to_exr

from shaderdemo_addon.blender import ui
from shaderdemo_addon.effects import EFFECTS


class PropRecorder:
    """Stands in for a panel's UILayout headless: every sub-layout is itself; each prop() is kept as
    (the struct's pointer, the property name)."""

    def __init__(self) -> None:
        self.props: set[tuple[int, str]] = set()

    def prop(self, struct, name, **_kwargs):
        self.props.add((struct.as_pointer(), name))
        return self

    def __getattr__(self, _name):
        return lambda *args, **kwargs: self


def drawn(panel, context) -> set[tuple[int, str]]:
    layout = PropRecorder()
    holder = SimpleNamespace(layout=layout)
    panel.draw(holder, context)
    if hasattr(panel, "draw_header"):
        panel.draw_header(holder, context)
    return layout.props


@pytest.fixture
def startup(addon):
    """Blender's startup file (Cube, Light, Camera) with Shader Demo as its engine; loaded afresh afterwards."""
    bpy.ops.wm.read_homefile(use_factory_startup=True)
    scene = bpy.context.scene
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 48, 36, 100
    yield scene
    bpy.ops.wm.read_homefile(use_factory_startup=True)  # the file the process started with (test_light_units)


def test_every_setting_is_in_its_effects_panel(addon, startup):
    cube, light = startup.objects["Cube"], startup.objects["Light"]
    cube.shaderdemo.shading_model = "CEL"  # the cel bands' panel shows for a Cel object
    startup.shaderdemo.inspector.stage = "SHADOW_MAP"  # its map choice shows with that stage
    light.data.type = "SPOT"  # a spot has both the shadow and the spot/point settings
    owners = {"Scene": startup, "Object": cube, "Light": light.data}
    panels = {(p.shaderdemo_effect, p.shaderdemo_owner, p.bl_space_type) for p in ui.EFFECT_PANELS}
    expected = {(effect.name, owner, space) for effect in EFFECTS for owner in effect.settings
                for space in ("VIEW_3D", "PROPERTIES")}
    assert panels == expected and len(ui.EFFECT_PANELS) == len(expected)  # each group once in both editors
    for panel in ui.EFFECT_PANELS:
        context = SimpleNamespace(scene=startup, active_object=light if panel.shaderdemo_owner == "Light" else cube,
                                  engine="SHADERDEMO")
        assert panel.poll(context), panel.__name__
        group = getattr(owners[panel.shaderdemo_owner].shaderdemo, panel.shaderdemo_effect)
        fields = set(type(group).__annotations__)
        shown = {name for pointer, name in drawn(panel, context) if pointer == group.as_pointer()}
        assert shown == fields, (panel.__name__, fields - shown)
        settings = next(e for e in EFFECTS if e.name == panel.shaderdemo_effect).settings[panel.shaderdemo_owner]
        assert hasattr(panel, "draw_header") == (settings.toggle is not None), panel.__name__


def test_panels_show_only_where_they_apply(addon, startup):
    cube, light = startup.objects["Cube"], startup.objects["Light"]

    def shown(effect: str, owner: str, active, engine="SHADERDEMO", space="VIEW_3D") -> bool:
        panel = next(p for p in ui.EFFECT_PANELS if (p.shaderdemo_effect, p.shaderdemo_owner, p.bl_space_type)
                     == (effect, owner, space))
        return bool(panel.poll(SimpleNamespace(scene=startup, active_object=active, engine=engine)))

    assert not shown("cel", "Object", cube)  # a Lit object has no bands
    cube.shaderdemo.shading_model = "CEL"
    assert shown("cel", "Object", cube)
    assert shown("outline", "Object", cube) and not shown("outline", "Object", light)  # the light is no mesh
    light.data.type = "SUN"
    assert shown("shadows", "Light", light) and not shown("local_lights", "Light", light)
    light.data.type = "POINT"
    assert shown("local_lights", "Light", light) and shown("shadows", "Light", light)  # its six faces' resolution
    light.data.type = "AREA"
    assert shown("shadows", "Light", light)
    assert shown("blur", "Scene", cube, space="PROPERTIES")
    assert not shown("blur", "Scene", cube, engine="CYCLES", space="PROPERTIES")  # another engine's Properties


def test_a_keyframed_effect_setting_animates_every_render_path(addon, startup, tmp_path):
    """The Cube's wave height keyframed (Object.shaderdemo.wave.height) and the blur's sigma
    (Scene.shaderdemo.blur.sigma): render_image, F12, an animation render and render_image again,
    in one process; the frame the animation rendered is the frame each other path renders."""
    cube = startup.objects["Cube"]
    startup.shaderdemo.light_units = "ORIGINAL"
    cube.shaderdemo.wave.enabled, cube.shaderdemo.wave.length = True, 1.0
    for frame, height, sigma in ((1, 0.0, 0.5), (3, 0.6, 4.0)):
        cube.shaderdemo.wave.height, startup.shaderdemo.blur.sigma = height, sigma
        cube.shaderdemo.wave.keyframe_insert("height", frame=frame)
        startup.shaderdemo.blur.keyframe_insert("sigma", frame=frame)
    startup.shaderdemo.blur.enabled = True
    startup.frame_start, startup.frame_end = 1, 3
    startup.frame_set(3)
    first = addon.render_image(startup)
    assert "blur_horizontal" in addon.last_frame_stats()["passes"]
    f12 = render_to_exr(startup, tmp_path / "f12.exr", as_active=True)
    assert np.abs(f12 - first).max() <= 1e-6
    startup.render.filepath = str(tmp_path / "frame_")
    with bpy.context.temp_override(scene=startup, view_layer=startup.view_layers[0]):
        bpy.ops.render.render(animation=True)
    frames = [load_exr(tmp_path / f"frame_{n:04d}.exr") for n in (1, 2, 3)]
    assert np.abs(frames[2] - first).max() <= 1e-6
    assert np.abs(frames[0] - frames[2]).max() > 0.05 and np.abs(frames[1] - frames[2]).max() > 0.01
    startup.frame_set(1)
    assert np.abs(addon.render_image(startup) - frames[0]).max() <= 1e-6
    assert addon.last_frame_stats()["waves"] == 0  # height 0 at frame 1: no wave drawn
