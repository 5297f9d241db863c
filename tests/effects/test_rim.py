"""Rim light: the GPU against its float64 reference on Lit and Cel spheres under an orthographic camera
(each pixel's normal known analytically), inside Saturate's clamp, through F12 and the render passes;
nothing compiled or changed without it; hard values (width 0, the lowest power, a huge strength, NaN and
Inf set as ID properties) render finite frames and are named."""

from __future__ import annotations

import math

import bpy
import numpy as np
from helpers.scenes import ortho_camera, ortho_pixel_centres, sphere, sun

from shaderdemo_addon.effects.rim import rim_reference
from shaderdemo_addon.effects.rim.settings import MIN_POWER

SIZE = 96
SCALE = 2.4
BASE = (0.7, 0.6, 0.5, 1.0)
RIM = {"color": (0.2, 0.6, 1.0), "strength": 1.5, "width": 0.8, "power": 2.0}
# a 96x48 UV sphere's interpolated normals are within ~1e-3 rad of the analytic sphere's; the rim's slope
# (strength x power / width, 3.75 here) makes that ~4e-3 at the band's outer part; RGBA32F rounding is far below
TOLERANCE = 1e-2


def rim_scene(scene):
    ortho_camera(scene, SCALE)
    ball = sphere(scene, segments=96, rings=48, color=BASE)
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.4, 0.3, 1.0), 0.8)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    return ball


def set_rim(ball, **values):
    rim = ball.shaderdemo.rim
    rim.enabled = True
    for name, value in {**RIM, **values}.items():
        setattr(rim, name, value)


def analytic_rim(**values):
    """The rim term per pixel of the unit sphere seen along -Z (the viewer is +Z everywhere), and r^2."""
    x, y = ortho_pixel_centres(SIZE, SIZE, SCALE)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1.0 - r2, 0.0, None))], axis=-1)
    rim = {**RIM, **values}
    return rim_reference(normals, np.array([0.0, 0.0, 1.0]), rim["color"], rim["strength"], rim["width"],
                         rim["power"]), r2


def test_the_rim_adds_its_reference_to_lit_and_cel_surfaces(addon, scene):
    ball = rim_scene(scene)
    scene.shaderdemo.saturate = False  # HDR: the rim adds without a clamp
    for model in ("LIT", "CEL"):
        ball.shaderdemo.shading_model = model
        ball.shaderdemo.rim.enabled = False
        without = addon.render_image(scene)
        assert addon.last_frame_stats()["slot_fillers"] == {}
        set_rim(ball)
        with_rim = addon.render_image(scene)
        stats = addon.last_frame_stats()
        assert stats["slot_fillers"] == {"lit_terms": ["rim"]}
        assert any(name.endswith(",+rim_lit_term]") for name in stats["shaders_compiled"])
        expected, r2 = analytic_rim()
        inside = r2 < 0.95**2
        error = np.abs((with_rim - without)[..., :3] - expected)[inside]
        assert error.max() < TOLERANCE, (model, error.max())
        assert expected[inside].max() > 0.5  # the band is there: an image without the rim would fail
        assert np.array_equal(with_rim[r2 > 1.05**2], without[r2 > 1.05**2])  # nothing outside the surface


def test_saturate_clamps_the_rim_with_the_lit_colour(addon, scene):
    ball = rim_scene(scene)
    scene.shaderdemo.saturate = True
    without = addon.render_image(scene)
    set_rim(ball, strength=4.0)
    with_rim = addon.render_image(scene)
    expected, r2 = analytic_rim(strength=4.0)
    inside = r2 < 0.95**2
    assert with_rim[..., :3][inside].max() <= 1.0
    clamped = np.clip(without[..., :3] + expected, 0.0, 1.0)
    assert np.abs(with_rim[..., :3] - clamped)[inside].max() < TOLERANCE


def test_an_object_without_a_rim_compiles_and_draws_nothing_of_it(addon, scene):
    ball = rim_scene(scene)
    other = sphere(scene, "Other", segments=32, rings=16, color=BASE)
    other.location.x, other.scale = 10.0, (0.1, 0.1, 0.1)  # off screen: a second object of the lit pass
    plain = addon.render_image(scene)
    set_rim(other)  # the rim on an object the camera does not see: the ball's variant stays as it was
    again = addon.render_image(scene)
    assert np.array_equal(plain, again)
    set_rim(ball, width=0.0)  # width 0: no rim at all
    assert np.array_equal(addon.render_image(scene), plain)
    stats = addon.last_frame_stats()
    assert stats["slot_fillers"] == {"lit_terms": ["rim"]}  # the other sphere's, drawn (off screen)
    ball.shaderdemo.rim.enabled = False
    other.shaderdemo.rim.enabled = False
    addon.render_image(scene)
    assert addon.last_frame_stats()["slot_fillers"] == {}


def test_hard_values_render_finite_frames_and_are_named(addon, scene):
    ball = rim_scene(scene)
    scene.shaderdemo.saturate = False
    set_rim(ball, power=MIN_POWER, strength=1.0e4, width=1.0)  # the property's ends: t^0.05 over the whole surface
    image = addon.render_image(scene)
    assert np.isfinite(image).all() and image[..., :3].max() > 1.0
    rim = ball.shaderdemo.rim
    for name, value in (("strength", math.inf), ("width", math.nan), ("power", 0.0), ("color", [math.nan] * 3)):
        rim[name] = value
    image = addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    named = {issue["property"] for issue in stats["invalid_values"]}
    assert {"rim.strength", "rim.width", "rim.power", "rim.color"} <= named, stats["invalid_values"]


def test_f12_and_the_combined_pass_hold_the_rim(addon, scene, tmp_path):
    ball = rim_scene(scene)
    scene.shaderdemo.saturate = False
    set_rim(ball)
    expected, r2 = analytic_rim()
    plain = addon.render_image(scene)  # render_image and F12 are one path: compare F12's file with it
    scene.render.filepath = str(tmp_path / "rim.exr")
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    bpy.ops.render.render(write_still=True, scene=scene.name)
    image = bpy.data.images.load(str(tmp_path / "rim.exr"))
    try:
        pixels = np.array(image.pixels[:], dtype=np.float32).reshape(SIZE, SIZE, 4)[::-1]
    finally:
        bpy.data.images.remove(image)
    assert np.allclose(pixels, plain, atol=1e-6)
    ball.shaderdemo.rim.enabled = False
    without = addon.render_image(scene)
    inside = r2 < 0.95**2
    assert np.abs((pixels - without)[..., :3] - expected)[inside].max() < TOLERANCE
