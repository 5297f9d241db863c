"""A World that Cycles bakes (the Sky Texture: scene/world_bake.py) does not stop the viewport: its frames
draw on with the World's Viewport Display colour, said in the warnings, while the bake runs in its own
process, and the first frame after it ends is lit by the Sky; F12 waits for it (and takes over a bake a
viewport started); a new state of the World stops the previous state's bake; a bake that fails is said
once a frame and not started again every frame; unregister leaves no bake running and no timer."""

from __future__ import annotations

import os
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
from helpers import world_cases
from helpers.renders import render_to_exr

from shaderdemo_addon.blender.engine import viewport_camera
from shaderdemo_addon.blender.render_api import evaluated_depsgraph
from shaderdemo_addon.draw.frame_graph import read_pixels
from shaderdemo_addon.effects import world as world_effect
from shaderdemo_addon.render.renderer import get_renderer
from shaderdemo_addon.scene import world_bake

BAKING = "Cycles is baking its light"


@pytest.fixture
def sky(scene):
    world_cases.sphere_scene(scene)
    scene.world = world_cases.sky_world()
    scene.world.color = (0.05, 0.05, 0.05)  # its Viewport Display colour: what a frame draws while it bakes
    get_renderer().effect_caches["world"].clear()
    yield scene
    world_effect.stop()
    world, scene.world = scene.world, None
    bpy.data.worlds.remove(world)


def viewport_frame(scene) -> tuple[np.ndarray, dict]:
    """One viewport redraw (a sample added to its accumulation) through the scene's camera."""
    depsgraph = evaluated_depsgraph(scene)
    camera = scene.camera.evaluated_get(depsgraph)
    size = world_cases.SIZE
    region_3d = SimpleNamespace(view_matrix=camera.matrix_world.inverted(),
                                window_matrix=camera.calc_matrix_camera(depsgraph, x=size, y=size))
    view = viewport_camera(SimpleNamespace(width=size, height=size), region_3d)
    texture, stats = get_renderer().render(depsgraph, view, "VIEWPORT", interactive=True)
    return read_pixels(texture)[::-1], stats


def pending():
    return list(get_renderer().effect_caches["world"].pending.values())


def baking(stats) -> bool:
    return any(BAKING in w for w in stats["warnings"])


def test_the_viewport_draws_on_while_the_sky_bakes_and_is_lit_by_it_after(addon, sky):
    image, stats = viewport_frame(sky)
    (job,) = pending()
    assert baking(stats) and stats["world_light"] is None and job.running()
    assert bpy.app.timers.is_registered(world_effect._bake_tick)  # redraws the viewports when it ends
    mask = world_cases.sphere_mask()
    np.testing.assert_allclose(image[mask][:, :3], 0.05, atol=2e-3)  # the Viewport Display colour's ambient
    job.process.wait()
    assert world_effect._bake_tick() is None  # nothing left to watch: the timer ends
    image, stats = viewport_frame(sky)
    assert not baking(stats) and stats["world_light"]["kind"] == "BAKE" and pending() == []
    assert image[mask][:, :3].mean() > 0.2  # lit by the default Sky (EEVEE: about 0.5 on the sphere)
    assert not os.path.exists(job.folder)


def test_f12_waits_for_the_bake_a_viewport_started(addon, sky, tmp_path):
    viewport_frame(sky)
    (job,) = pending()
    image = render_to_exr(sky, tmp_path / "f12.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert stats["world_light"]["kind"] == "BAKE" and not baking(stats) and pending() == []
    assert job.process.returncode == 0  # that bake's result, not a second one
    assert image[world_cases.sphere_mask()][:, :3].mean() > 0.2


def test_a_new_state_of_the_world_stops_the_previous_bake(addon, sky):
    viewport_frame(sky)
    (first,) = pending()
    sky.world.node_tree.nodes["Sky Texture"].sun_rotation += 0.5  # as a dragged slider
    _image, stats = viewport_frame(sky)
    (second,) = pending()
    assert second is not first and baking(stats)
    assert first.process.returncode not in (None, 0) and not os.path.exists(first.folder)  # killed, removed


def test_a_failed_bake_is_said_and_not_started_again_every_frame(addon, sky, monkeypatch, tmp_path):
    failing = tmp_path / "no_such_job.py"  # the bake's Blender cannot run it: exits non-zero
    monkeypatch.setattr(world_bake, "JOB", failing)
    viewport_frame(sky)
    (job,) = pending()
    job.process.wait()
    for _frame in range(2):
        _image, stats = viewport_frame(sky)
        assert any(f"could not bake World '{sky.world.name}'" in w and "Viewport Display colour" in w
                   for w in stats["warnings"]), stats["warnings"]
        assert pending() == [] and stats["world_light"] is None


def test_unregister_leaves_no_bake_running_and_no_timer(addon, sky):
    viewport_frame(sky)
    (job,) = pending()
    world_effect.stop()
    assert not job.running() and not os.path.exists(job.folder)
    assert not bpy.app.timers.is_registered(world_effect._bake_tick) and pending() == []
