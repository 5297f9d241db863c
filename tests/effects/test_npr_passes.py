"""The NPR render passes through F12 into a multilayer EXR: Outline (hull and screen-space outlines alone,
non-zero exactly where they change the image, averaged like Combined), Pre-Blur (the image the blur
reads), Cel Band (the band index against cel_reference), and the pass inspector showing render passes."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.exr import layer_passes
from helpers.scenes import cube, ortho_camera, ortho_pixel_centres, sphere, sun, unit
from helpers.renders import multilayer_exr

from shaderdemo_addon.effects import cel
from shaderdemo_addon.effects.inspector import shown_pass
from shaderdemo_addon.scene.render_passes import MADE, OURS

MAGENTA, GREEN = (1.0, 0.0, 1.0), (0.0, 1.0, 0.0)


def f12_passes(scene, path, **flags) -> dict:
    """F12 of `scene` with the view layer's passes `flags` (ours: use_pass_outline, ...; Blender's:
    use_pass_z, ...) on: {pass name: (H, W, C) array, row 0 at the top}."""
    layer = scene.view_layers[0]
    for flag, value in flags.items():
        setattr(layer.shaderdemo if hasattr(layer.shaderdemo, flag) else layer, flag, value)
    multilayer_exr(scene, path)
    with bpy.context.temp_override(scene=scene, view_layer=layer):
        bpy.ops.render.render(write_still=True)
    return layer_passes(path, layer.name)  # each pass in its channel order


def outlined_scene(scene):
    """A hull-outlined sphere (magenta, 3 px) on the left, a screen-outlined cube (green, 4 px) on the
    right, lit grey, over the fixture's blue background."""
    ortho_camera(scene, 4.0)
    scene.render.resolution_x, scene.render.resolution_y = 96, 64
    ball = sphere(scene, "Ball", radius=0.7, segments=32, rings=16)
    ball.location.x = -1.0
    box = cube(scene, "Box", size=1.0)
    box.location.x = 1.1
    box.rotation_euler = (0.3, 0.4, 0.2)
    sun(scene, "Key", (1, 1, 1), (0.4, 0.3, 1.0), 0.8)
    for ob, mode, color, width in ((ball, "HULL", MAGENTA, 3.0), (box, "SCREEN", GREEN, 4.0)):
        outline = ob.shaderdemo.outline
        outline.mode, outline.color, outline.width_mode, outline.width = mode, color, "PIXELS", width
    return ball, box


def set_outlines(scene, on: bool) -> None:
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.shaderdemo.outline.enabled = on


def outline_on_and_off(scene, tmp_path, samples: int) -> tuple[dict, dict]:
    scene.shaderdemo.sampling.render_samples = samples
    set_outlines(scene, False)
    off = f12_passes(scene, tmp_path / "off.exr", use_pass_outline=True)
    set_outlines(scene, True)
    on = f12_passes(scene, tmp_path / "on.exr")
    return on, off


def test_outline_pass_is_the_outlines_alone_where_they_change_the_image(addon, scene, tmp_path):
    """One sample: the Combined with outlines is the Outline pass premultiplied over the Combined
    without (exactly, float32), it differs exactly where the pass's alpha is above 0, both kinds are
    in it, and with the outlines off the pass is 0 everywhere."""
    outlined_scene(scene)
    on, off = outline_on_and_off(scene, tmp_path, 1)
    assert not off["Outline"].any()  # nothing drawn: exactly 0
    outline = on["Outline"]
    alpha = outline[..., 3]
    over = outline[..., :3] + (1.0 - alpha[..., None]) * off["Combined"][..., :3]
    assert np.abs(on["Combined"][..., :3] - over).max() < 1e-6
    changed = np.any(on["Combined"] != off["Combined"], axis=-1)
    assert np.array_equal(changed, alpha > 0.0)
    stats = addon.last_frame_stats()
    assert "Outline" in stats["render_passes"] and "outline_hulls" in stats["passes"]
    left, right = alpha[:, :48], alpha[:, 48:]
    hull_rgb, screen_rgb = outline[:, :48, :3], outline[:, 48:, :3]
    assert (left == 1.0).sum() > 50 and np.all(hull_rgb[left > 0] == np.array(MAGENTA) * left[left > 0][:, None])
    assert (right == 1.0).sum() > 50 and ((right > 0) & (right < 1)).any()  # the screen outline is anti-aliased
    assert np.abs(screen_rgb[right > 0] - np.array(GREEN) * right[right > 0][:, None]).max() < 1e-6


def test_outline_pass_with_samples_is_averaged_like_combined(addon, scene, tmp_path):
    """Eight samples: the pass is the mean of the samples' outlines, so over the background (the same
    in every sample) the Combined is the pass over the Combined without, and only there do edges differ
    by more than the samples' mixing; nothing outside the pass's alpha changes."""
    outlined_scene(scene)
    on, off = outline_on_and_off(scene, tmp_path, 8)
    assert addon.last_frame_stats()["samples"] == 8
    outline = on["Outline"]
    alpha = outline[..., 3]
    changed = np.any(np.abs(on["Combined"] - off["Combined"]) > 1e-6, axis=-1)
    assert not (changed & (alpha == 0.0)).any()  # no change where no outline is
    assert ((alpha > 0.0) & (alpha < 1.0)).sum() > 30  # edges covered by some samples only
    assert changed[alpha > 0.02].all()
    background = np.all(np.abs(off["Combined"][..., :3] - (0.1, 0.2, 0.3)) < 1e-7, axis=-1)
    over = outline[..., :3] + (1.0 - alpha[..., None]) * off["Combined"][..., :3]
    assert np.abs(on["Combined"][..., :3] - over)[background].max() < 1e-5
    assert (background & (alpha > 0) & (alpha < 1)).sum() > 20


def test_hull_outline_behind_another_object_is_not_in_the_pass(addon, scene, tmp_path):
    """A cube in front of the hull-outlined sphere's rim (no outline of its own) hides that part of the
    outline: the pass is 0 over the cube (IndexOB), and still changes the Combined exactly where it is
    above 0; without the cube the hull is drawn there."""
    ball, box = outlined_scene(scene)
    ball.shaderdemo.outline.enabled = True
    box.location, box.rotation_euler = (-0.2, 0.0, 2.0), (0.0, 0.0, 0.0)  # over the sphere's right rim
    box.pass_index = 3
    box.hide_render = True
    alone = f12_passes(scene, tmp_path / "alone.exr", use_pass_outline=True, use_pass_object_index=True)
    box.hide_render = False
    on = f12_passes(scene, tmp_path / "front.exr")
    cover = on["IndexOB"][..., 0] == 3.0
    assert cover.sum() > 100
    hidden = cover & (alone["Outline"][..., 3] > 0)
    assert hidden.sum() > 10  # the outline runs under the cube
    assert not on["Outline"][..., 3][cover].any()
    ball.shaderdemo.outline.enabled = False
    off = f12_passes(scene, tmp_path / "none.exr")
    changed = np.any(on["Combined"] != off["Combined"], axis=-1)
    assert np.array_equal(changed, on["Outline"][..., 3] > 0.0)


def test_outline_pass_costs_nothing_unless_asked(addon, scene, tmp_path):
    outlined_scene(scene)
    set_outlines(scene, True)
    f12_passes(scene, tmp_path / "plain.exr", use_pass_outline=False)
    stats = addon.last_frame_stats()
    assert "Outline" not in stats["render_passes"]
    assert not any(t["name"] == "pass_outline" for t in stats["textures"])


def blur_scene(scene):
    """Lit sphere and cube with a spot light (its widget drawn in F12 when asked), four samples, a full
    blur."""
    ortho_camera(scene, 4.0)
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    sphere(scene, "Ball", radius=0.7, segments=32, rings=16).location.x = -0.8
    cube(scene, "Box", size=0.9).location.x = 0.9
    sun(scene, "Key", (1, 1, 1), (0.4, 0.3, 1.0), 0.8)
    spot = bpy.data.objects.new("Spot", bpy.data.lights.new("Spot", "SPOT"))
    scene.collection.objects.link(spot)
    spot.location = (0.0, 1.0, 3.0)
    scene.shaderdemo.sampling.render_samples = 4
    blur = scene.shaderdemo.blur
    blur.enabled, blur.sigma, blur.strength = True, 3.0, 1.0


def test_pre_blur_is_the_image_the_blur_reads(addon, scene, tmp_path):
    """Four samples: with the blur on, Pre-Blur equals the Combined of the same frame with the blur off and
    differs from the blurred Combined; with the blur off it is the Combined. The light widgets (drawn
    after the blur) and the inspector (after everything) are in neither."""
    blur_scene(scene)
    blurred = f12_passes(scene, tmp_path / "blurred.exr", use_pass_pre_blur=True)
    assert addon.last_frame_stats()["samples"] == 4 and "Pre-Blur" in addon.last_frame_stats()["render_passes"]
    scene.shaderdemo.blur.enabled = False
    sharp = f12_passes(scene, tmp_path / "sharp.exr")
    assert "pre_blur_copy" in addon.last_frame_stats()["passes"]
    assert np.abs(blurred["Pre-Blur"] - sharp["Combined"]).max() < 1e-6
    assert np.abs(sharp["Pre-Blur"] - sharp["Combined"]).max() < 1e-6
    assert np.abs(blurred["Pre-Blur"] - blurred["Combined"]).max() > 0.1
    scene.shaderdemo.widgets.in_render = True
    for blur_on in (True, False):
        scene.shaderdemo.blur.enabled = blur_on
        with_widgets = f12_passes(scene, tmp_path / f"widgets_{blur_on}.exr")
        assert "light_widgets" in addon.last_frame_stats()["passes"]
        assert np.abs(with_widgets["Pre-Blur"] - sharp["Combined"]).max() < 1e-6, blur_on
        reference = blurred["Combined"] if blur_on else sharp["Combined"]
        assert np.abs(with_widgets["Combined"] - reference).max() > 0.1  # the widget lines are drawn
    scene.shaderdemo.inspector.stage = "NORMALS"
    scene.shaderdemo.sampling.render_samples = 1
    inspected = f12_passes(scene, tmp_path / "inspected.exr")
    scene.shaderdemo.inspector.stage = "FINAL"
    scene.shaderdemo.widgets.in_render = False
    plain = f12_passes(scene, tmp_path / "plain.exr")
    assert np.abs(inspected["Pre-Blur"] - plain["Combined"]).max() < 1e-6
    assert np.abs(inspected["Combined"] - plain["Combined"]).max() > 0.1


def test_pre_blur_costs_nothing_unless_asked(addon, scene, tmp_path):
    blur_scene(scene)
    scene.shaderdemo.blur.enabled = False
    f12_passes(scene, tmp_path / "plain.exr", use_pass_pre_blur=False)
    stats = addon.last_frame_stats()
    assert "pre_blur_copy" not in stats["passes"] and "Pre-Blur" not in stats["render_passes"]


def test_cel_band_pass_is_the_band_of_the_analytic_light(addon, scene, tmp_path):
    """A cel sphere lit by one sun: the Cel Band pass (1 the brightest band) is the band of cel_reference
    for the analytic N.L at each pixel, away from the band borders; 0 off the sphere."""
    ortho_camera(scene, 2.4)
    ball = sphere(scene, color=(0.9, 0.8, 0.7, 1.0))
    ball.shaderdemo.shading_model = "CEL"
    key = sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 1.0)
    scene.render.resolution_x = scene.render.resolution_y = 96
    band = f12_passes(scene, tmp_path / "cel.exr", use_pass_cel_band=True)["Cel Band"][..., 0]
    x, y = ortho_pixel_centres(96, 96, 2.4)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1 - r2, 0, None))], axis=-1)
    intensity = np.clip(normals @ unit(np.array(key.matrix_world.to_3x3().col[2])), 0.0, 1.0)
    thresholds, factors = np.array(cel.ORIGINAL_THRESHOLDS), np.array(cel.ORIGINAL_FACTORS)
    factor = cel.cel_reference(intensity, thresholds, factors)
    expected = 1 + np.argmin(np.abs(factor[..., None] - factors), axis=-1)  # the band whose factor it is
    away = (r2 < 0.95**2) & (np.min(np.abs(intensity[..., None] - thresholds), axis=-1) > 0.01)
    assert away.sum() > 0.5 * (r2 < 0.81).sum()
    assert np.array_equal(band[away], expected[away].astype(np.float32))
    assert set(np.unique(band[r2 < 0.81])) == {1.0, 2.0, 3.0, 4.0}
    assert not band[r2 > 1.05**2].any()  # the background: not cel


def inspected_scene(scene, light_group: bool = True):
    """Every pass has something to show: a hull-outlined cel sphere (pass index 2) and a lit cube
    (pass index 5) on a floor, a shadowing sun in light group "key", the blur on."""
    ortho_camera(scene, 4.0, location=(0.0, -6.0, 8.0), rotation=(0.6, 0.0, 0.0))
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    floor = cube(scene, "Floor", size=1.0)
    floor.scale, floor.location = (4.0, 4.0, 0.1), (0.0, 0.0, -0.05)
    ball = sphere(scene, "Ball", radius=0.6, segments=32, rings=16)
    ball.location, ball.pass_index = (-0.8, 0.0, 0.6), 2
    ball.shaderdemo.shading_model = "CEL"
    ball.shaderdemo.outline.enabled, ball.shaderdemo.outline.color = True, MAGENTA
    box = cube(scene, "Box", size=0.8)
    box.location, box.pass_index = (0.9, 0.2, 0.4), 5
    key = sun(scene, "Key", (1, 1, 1), (0.4, -0.3, 1.0), 0.8, shadow=True)
    if light_group:
        scene.view_layers[0].lightgroups.add(name="key")
        key.lightgroup = "key"
    scene.shaderdemo.blur.enabled, scene.shaderdemo.blur.strength = True, 0.5
    return ball, box, key


def test_the_render_pass_choices_are_every_pass_we_make():
    named = {name for name, _, _ in shown_pass.FIXED.values()}
    assert named == {f.name for f in (*MADE.values(), *OURS.values())}


def test_the_inspector_shows_every_render_pass_in_f12(addon, scene, tmp_path):
    """Each choice of the Render Pass stage, in F12 with the view layer asking for none of them: the pass
    is made for the inspector (the stats list it, the last pass is the inspector's) and shown as its
    display rule says, against the same pass written to the EXR by the view layer."""
    _, _, key = inspected_scene(scene)
    flags = {flag: True for flag in (*MADE, *OURS)}
    written = f12_passes(scene, tmp_path / "passes.exr", use_pass_shadow_factors=True, **flags)
    final = written["Combined"]
    f12_passes(scene, tmp_path / "none.exr", use_pass_shadow_factors=False, **{flag: False for flag in flags})
    inspector = scene.shaderdemo.inspector
    inspector.stage, inspector.light_group = "RENDER_PASS", "key"
    shown = {}
    for choice, _, _ in shown_pass.ITEMS:
        inspector.render_pass = choice
        shown[choice] = f12_passes(scene, tmp_path / f"{choice}.exr")["Combined"]
        stats = addon.last_frame_stats()
        name = shown_pass.FIXED[choice][0] if choice in shown_pass.FIXED else \
            {"LIGHT_GROUP": "Combined_key", "SHADOW_FACTOR": f"Shadow_{key.name}"}[choice]
        assert stats["passes"][-1] == "inspect" and name in stats["render_passes"], (choice, stats["warnings"])
        assert "RENDER_PASS" in stats["stages"] and np.isfinite(shown[choice]).all()
        assert np.abs(shown[choice] - final).max() > 0.05, choice
    for choice in ("OUTLINE", "PRE_BLUR"):  # colours with alpha, as they are
        assert np.abs(shown[choice] - written[shown_pass.FIXED[choice][0]]).max() < 1e-6, choice
    for choice, name in (("SHADOW", "Shadow"), ("EMIT", "Emit"), ("ENV", "Env"), ("LIGHT_GROUP", "Combined_key")):
        assert np.abs(shown[choice][..., :3] - written[name][..., :3]).max() < 1e-6, choice
        assert np.all(shown[choice][..., 3] == 1.0)
    for choice, name in (("MIST", "Mist"), ("SHADOW_FACTOR", f"Shadow_{key.name}")):
        grey = np.clip(written[name][..., 0], 0.0, 1.0)
        assert np.abs(shown[choice][..., :3] - grey[..., None]).max() < 1e-6, choice
    normal = written["Normal"]
    surface = np.linalg.norm(normal, axis=-1) > 0.5
    assert np.abs(shown["NORMAL"][..., :3][surface] - (normal[surface] * 0.5 + 0.5)).max() < 1e-6
    depth = written["Depth"][..., 0]
    grey = shown["DEPTH"][..., 0]
    assert np.all(grey[depth >= 1e9] == 0.0) and (depth < 1e9).any()
    near, far = np.argmin(np.where(depth < 1e9, depth, np.inf)), np.argmax(np.where(depth < 1e9, depth, -np.inf))
    assert grey.flat[near] > grey.flat[far] > 0.0  # near bright
    for choice, name in (("INDEXOB", "IndexOB"), ("INDEXMA", "IndexMA"), ("CEL_BAND", "Cel Band")):
        index = written[name][..., 0]
        colours = {value: np.unique(shown[choice][index == value][..., :3], axis=0) for value in np.unique(index)}
        assert all(len(c) == 1 for c in colours.values()), choice  # one false colour per index
        assert len({tuple(c[0]) for c in colours.values()}) == len(colours), choice  # distinct
        if 0.0 in colours:
            assert not colours[0.0].any()  # 0 is black
    assert len(np.unique(written["IndexOB"][..., 0])) >= 3 and len(np.unique(written["Cel Band"][..., 0])) >= 3


def test_the_viewport_inspector_shows_a_render_pass_and_otherwise_writes_none(addon, scene):
    """In Rendered shading: the final image makes no render pass; the Render Pass stage makes the one it
    shows (object indices as false colours, the light group's light); an unknown light group falls back
    to the final image with a warning."""
    from helpers.viewport import Viewport

    inspected_scene(scene)
    viewport = Viewport(scene, 64, 48)
    try:
        final = viewport.draw()
        assert addon.last_frame_stats()["render_passes"] == []
        inspector = scene.shaderdemo.inspector
        inspector.stage, inspector.render_pass = "RENDER_PASS", "INDEXOB"
        indices = viewport.draw()
        stats = addon.last_frame_stats()
        assert stats["render_passes"] == ["IndexOB"] and stats["passes"][-1] == "inspect"
        colours = np.unique(np.round(indices[..., :3].reshape(-1, 3), 3), axis=0)  # (the display's 1e-6 filtering)
        assert len(colours) == 3  # the background (black), the ball, the box (the floor's index is 0 too)
        inspector.render_pass, inspector.light_group = "LIGHT_GROUP", "key"
        group = viewport.draw()
        assert addon.last_frame_stats()["render_passes"] == ["Combined_key"]
        assert np.abs(group - final).max() > 0.05
        inspector.light_group = "nobody"
        fallback = viewport.draw()
        stats = addon.last_frame_stats()
        assert "inspect" not in stats["passes"] and any("inspector" in w for w in stats["warnings"])
        assert np.array_equal(fallback, final)
    finally:
        viewport.free()


@pytest.mark.parametrize("flag", [*MADE, *OURS, "use_pass_shadow_factors", "light_group"])
def test_each_pass_alone_renders(addon, scene, flag):
    """Each pass asked alone (its surface draw then compiles only what it needs, so uniforms the others
    use are compiled out) with lit, cel, blended and spot-lit surfaces: made, and no error."""
    _, box, key = inspected_scene(scene, light_group=flag == "light_group")  # (a group is made in every F12)
    layer = scene.view_layers[0]
    if flag != "light_group":
        setattr(layer.shaderdemo if hasattr(layer.shaderdemo, flag) else layer, flag, True)
    box.active_material.surface_render_method = "BLENDED"
    spot = bpy.data.objects.new("Spot", bpy.data.lights.new("Spot", "SPOT"))  # shadowed, as Blender's default
    scene.collection.objects.link(spot)
    spot.location = (0.0, 0.0, 3.0)
    addon.render_image(scene, 48, 32)  # raises what the frame raised
    expected = {"use_pass_shadow_factors": [f"Shadow_{key.name}", f"Shadow_{spot.name}"],
                "light_group": ["Combined_key"]}
    made = expected[flag] if flag in expected else [(MADE | OURS)[flag].name]
    assert addon.last_frame_stats()["render_passes"] == made
