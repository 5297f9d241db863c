"""Depth fog: the frame blended with the fog colour by view distance, against its float64 reference
(effects/fog: fog_reference) on an orthographic and a perspective camera, both falloffs; only when on;
premultiplied over a transparent film; bad values clamped; F12 gives the same image."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers.scenes import BACKGROUND, link, ortho_camera, sun
from helpers.renders import render_to_exr

from shaderdemo_addon.effects.fog import FogValues, fog_amount_reference, fog_reference

SIZE = 64
DISTANCE = 20.0  # the plane's view depth: the camera at z = 20 looks down at a plane at z = 0
TOLERANCE = 1e-5  # float32 GPU arithmetic against float64


def plane(scene, half: float):
    mesh = bpy.data.meshes.new("FogPlane")
    mesh.from_pydata([(-half, -half, 0.0), (half, -half, 0.0), (half, half, 0.0), (-half, half, 0.0)], [],
                     [(0, 1, 2, 3)])
    return link(scene, "FogPlane", mesh)


def camera(scene, kind: str):
    if kind == "ORTHO":
        return ortho_camera(scene, 12.0, location=(0.0, 0.0, DISTANCE))
    data = bpy.data.cameras.new("FogCamera")
    data.lens = 50.0
    cam = link(scene, "FogCamera", data)
    cam.location = (0.0, 0.0, DISTANCE)
    scene.camera = cam
    return cam


def fog_scene(scene, kind: str):
    camera(scene, kind)
    plane(scene, 4.0)
    sun(scene, "Key", (1.0, 0.9, 0.8), (0.2, 0.3, 1.0))
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    fog = scene.shaderdemo.fog
    fog.color, fog.start, fog.end, fog.density = (0.9, 0.5, 0.2), 5.0, 50.0, 0.8
    return fog


def window_depth_image(scene, plain: np.ndarray, view_depth: float) -> tuple[np.ndarray, np.ndarray]:
    """(window depth of every pixel, which pixels are unambiguous): the plane's analytic depth where it
    is drawn, 1 where the background is; pixels within 2 of the plane's edge are left out."""
    depsgraph = bpy.context.evaluated_depsgraph_get()
    projection = np.array(scene.camera.calc_matrix_camera(depsgraph, x=SIZE, y=SIZE), dtype=np.float64)
    clip = projection @ np.array([0.0, 0.0, -view_depth, 1.0])
    window = clip[2] / clip[3] * 0.5 + 0.5
    covered = np.abs(plain - BACKGROUND).max(axis=-1) > 1e-6
    interior = covered.copy()
    exterior = ~covered
    for axis in (0, 1):
        for shift in (-2, -1, 1, 2):
            interior &= np.roll(covered, shift, axis=axis)
            exterior &= ~np.roll(covered, shift, axis=axis)
    return np.where(covered, window, 1.0), interior | exterior, projection


@pytest.mark.parametrize("kind", ["ORTHO", "PERSP"])
@pytest.mark.parametrize("falloff", ["LINEAR", "EXPONENTIAL"])
def test_fog_is_its_reference_by_view_distance(addon, scene, kind, falloff):
    fog = fog_scene(scene, kind)
    fog.falloff = falloff
    plain = addon.render_image(scene, SIZE, SIZE)
    assert "fog" not in addon.last_frame_stats()["passes"]  # off: no pass
    fog.enabled = True
    fogged = addon.render_image(scene, SIZE, SIZE)
    assert "fog" in addon.last_frame_stats()["passes"]
    depth, clear, projection = window_depth_image(scene, plain, DISTANCE)
    assert clear.sum() > SIZE * SIZE * 0.8 and (depth < 1.0).sum() > SIZE * SIZE * 0.3
    values = FogValues(tuple(fog.color), fog.start, fog.end, falloff, fog.density, True)
    expected = fog_reference(plain, depth, projection, values)
    assert np.abs(fogged - expected)[clear].max() < TOLERANCE
    t = (DISTANCE - 5.0) / 45.0
    amount = 0.8 * (t if falloff == "LINEAR" else 1.0 - math.exp(-3.0 * t))
    assert fog_amount_reference(depth, projection, values)[depth < 1.0] == pytest.approx(amount, abs=1e-6)
    assert np.abs(fogged - plain)[..., :3].max(axis=-1)[clear & (depth < 1.0)].min() > 0.02  # visibly fogged


def test_fog_over_a_transparent_film_is_premultiplied(addon, scene):
    fog = fog_scene(scene, "ORTHO")
    scene.render.film_transparent = True
    plain = addon.render_image(scene, SIZE, SIZE)
    fog.enabled = True
    fogged = addon.render_image(scene, SIZE, SIZE)
    background = plain[..., 3] == 0.0
    assert background.sum() > 100
    assert np.allclose(fogged[background], [0.9 * 0.8, 0.5 * 0.8, 0.2 * 0.8, 0.8], atol=1e-6)
    fog.background = False
    assert np.array_equal(addon.render_image(scene, SIZE, SIZE)[background], plain[background])


def test_fog_before_the_blur_in_the_post_chain(addon, scene):
    fog = fog_scene(scene, "ORTHO")
    fog.enabled = scene.shaderdemo.blur.enabled = True
    addon.render_image(scene, SIZE, SIZE)
    passes = addon.last_frame_stats()["passes"]
    assert passes.index("fog") < passes.index("blur_upscale_composite")


def test_bad_fog_values_are_clamped_with_a_warning(addon, scene):
    fog = fog_scene(scene, "PERSP")
    fog.enabled = True
    fog["start"], fog["end"], fog["density"] = float("nan"), float("inf"), 5.0
    image = addon.render_image(scene, SIZE, SIZE)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    flagged = {i["property"] for i in stats["invalid_values"]}
    assert {"fog.start", "fog.end", "fog.density"} <= flagged, stats["invalid_values"]
    fog["start"], fog["end"], fog["density"] = 10.0, 5.0, 1.0  # end before start: full fog past the start
    image = addon.render_image(scene, SIZE, SIZE)
    assert np.allclose(image[SIZE // 2, SIZE // 2], [0.9, 0.5, 0.2, 1.0], atol=1e-6)


def test_f12_fog_is_render_image(addon, scene, tmp_path):
    fog = fog_scene(scene, "PERSP")
    fog.enabled = True
    fog.falloff = "EXPONENTIAL"
    expected = addon.render_image(scene, SIZE, SIZE)
    assert np.abs(render_to_exr(scene, tmp_path / "fog.exr") - expected).max() <= 1e-6
