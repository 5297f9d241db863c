"""Stereo and multiview through F12: every view drawn with its own camera (Blender's per-view camera
matrix and shift), written as individual files; a panoramic camera is refused with a clear message."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.exr import read_image
from helpers.stereo import INTEROCULAR, perspective_camera, stereo_scene


def f12_views(scene, tmp_path) -> dict[str, np.ndarray]:
    scene.render.filepath = str(tmp_path / "stereo.exr")
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    settings.exr_codec = "ZIP"  # Blender's default (a new scene starts at NONE)
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=True)  # individual files: stereo_L.exr, stereo_R.exr
    # Read with OpenEXR (tests/helpers/exr.py): 4.2 loads a file with a multiView attribute as an empty stereo image.
    return {view: read_image(tmp_path / f"stereo_{view}.exr") for view in ("L", "R")}


def centroid(image: np.ndarray, color) -> np.ndarray:
    """Mean (row, column) of the pixels closest in hue to `color` (a red or a green object)."""
    channel = int(np.argmax(color[:3]))
    others = [c for c in range(3) if c != channel]
    mask = image[..., channel] > 1.5 * image[..., others].max(axis=-1) + 0.02
    return np.argwhere(mask).mean(axis=0)


def test_parallel_stereo_views_are_the_cameras_moved_apart(addon, scene, tmp_path):
    camera = stereo_scene(scene, "PARALLEL")
    views = f12_views(scene, tmp_path)
    scene.render.use_multiview = False
    for view, side in (("L", -1.0), ("R", 1.0)):
        moved = perspective_camera(scene, f"Camera{view}", (side * INTEROCULAR / 2, -6.0, 0.0))
        reference = addon.render_image(scene, camera=moved)
        assert np.abs(views[view] - reference).max() <= 1e-4, view
    assert np.abs(views["L"] - views["R"]).max() > 0.2  # two different pictures, neither empty
    assert views["R"][..., 3].min() == 1.0 and views["L"][..., 3].min() == 1.0
    del camera


def test_off_axis_stereo_converges_at_the_convergence_distance(addon, scene, tmp_path):
    stereo_scene(scene, "OFFAXIS")
    views = f12_views(scene, tmp_path)
    scene.render.use_multiview = False
    mono = addon.render_image(scene)
    red, green = (0.9, 0.3, 0.2), (0.2, 0.8, 0.3)
    at_convergence = [centroid(views[v], red) for v in ("L", "R")]
    assert np.abs(at_convergence[0] - at_convergence[1]).max() < 0.3  # no parallax on the convergence plane
    assert np.abs(at_convergence[0] - centroid(mono, red)).max() < 0.3
    near_l, near_r = centroid(views["L"], green), centroid(views["R"], green)
    # Nearer than convergence: crossed parallax, the left eye sees it further right. The expected
    # disparity: interocular x focal length in pixels x (1/3 m - 1/6 m).
    focal_px = 64 * 50.0 / 36.0
    assert near_l[1] - near_r[1] == pytest.approx(INTEROCULAR * focal_px * (1 / 3 - 1 / 6), abs=0.6)


def test_a_panoramic_camera_is_refused_with_a_message(addon, scene):
    camera = perspective_camera(scene)
    scene.camera = camera
    camera.data.type = "PANO"
    with pytest.raises(addon.UserError, match="panoramic"):
        addon.render_image(scene, 16, 16)
