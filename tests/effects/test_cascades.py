"""Sun cascades: shadows that hold at any floor size, do not shimmer, and show what they are."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.scenes import cube, ortho_camera, sun
from helpers.renders import render_to_exr
from helpers.viewport import Viewport

from scripts import shadow_truth
from shaderdemo_addon.effects.shadows import cascades
from shaderdemo_addon.scene.camera import CameraView

WIDTH, HEIGHT = 128, 96


@pytest.fixture
def teapot_floor(addon, scene):
    """The shadow-truth scene (shadow_truth.py) in the test scene: teapot, floor of 200, sun, camera."""
    def build(floor_size):
        return shadow_truth.teapot_scene(scene, floor_size, addon)
    return build


@pytest.mark.parametrize("floor_size", [8.0, 50.0, 200.0])
def test_shadow_holds_at_any_floor_size_with_the_defaults(addon, scene, teapot_floor, floor_size):
    """The teapot's shadow against BVH ray casts towards the sun: IoU >= 0.95 on floors of 8, 50
    and 200 units with the default settings (4 cascades sharing a 2048 map; measured 0.98-0.99; the
    fit to every receiver it replaces gave 0.79 on 200 at this map size)."""
    teapot, key, _camera = teapot_floor(floor_size)
    props = scene.shaderdemo
    assert (props.shadows.cascade_count, props.shadows.resolution, props.shadows.filter) == (4, "2048", "PCF3")
    result = shadow_truth.shadow_iou(scene, teapot, key, floor_size, WIDTH, HEIGHT, addon)
    assert result["truth_pixels"] > 800 and result["floor_pixels"] > 5000
    assert result["iou"] >= 0.95, result
    addon.render_image(scene, WIDTH, HEIGHT)
    maps = addon.last_frame_stats()["shadow_maps"]
    assert len(maps) == 1 and len(maps[0]["cascades"]) == 4


def test_a_quarter_texel_camera_move_does_not_shimmer(addon, scene, teapot_floor):
    """The camera moved sideways by a quarter texel of the first cascade: no shadow edge moves by more
    than a pixel where the ray-cast truth does not (defaults, and coarse texels of 1 cascade at 512,
    about 10 pixels each). Without the whole-texel snapping the coarse edges move by several pixels:
    the measurement sees shimmer when there is some."""
    teapot, key, _camera = teapot_floor(200.0)
    result = shadow_truth.shimmer(scene, teapot, key, 200.0, WIDTH, HEIGHT, addon)
    assert result["steps"][0]["compared_pixels"] > 5000
    assert result["steps"][0]["max_displacement_px"] <= 1.0, result
    props = scene.shaderdemo
    props.shadows.cascade_count, props.shadows.resolution = 1, "512"
    coarse = shadow_truth.shimmer(scene, teapot, key, 200.0, WIDTH, HEIGHT, addon, steps=(1, 2))
    assert coarse["texel_world"] > 0.1  # ~10 pixels a texel near the teapot
    assert all(step["max_displacement_px"] <= 1.0 for step in coarse["steps"]), coarse
    cascades.SNAP = False
    try:
        unsnapped = shadow_truth.shimmer(scene, teapot, key, 200.0, WIDTH, HEIGHT, addon)
    finally:
        cascades.SNAP = True
    assert unsnapped["steps"][0]["max_displacement_px"] > 2.0 and unsnapped["steps"][0]["beyond_one_pixel"] > 10


def test_stats_list_the_cascades_which_split_the_view_and_follow_the_camera(addon, scene, teapot_floor):
    teapot, key, camera = teapot_floor(50.0)
    props = scene.shaderdemo
    for count in (1, 2, 3, 4):
        props.shadows.cascade_count = count
        image = addon.render_image(scene, 64, 48)
        assert np.isfinite(image).all()
        stats = addon.last_frame_stats()
        (sun_map,) = stats["shadow_maps"]
        assert stats["passes"] == [f"shadow_depth:{key.name}", "lit_objects"]
        levels = sun_map["cascades"]
        assert [c["index"] for c in levels] == list(range(count))
        tile = 2048 if count == 1 else 1024  # the cascades share the 2048 map
        assert sun_map["resolution"] == tile and sun_map["size"] == [tile * min(count, 2), tile * (2 if count > 2 else 1)]
        assert all(c["ms"] is not None and c["ms"] >= 0 and c["casters"] >= 1 for c in levels)
        splits = [levels[0]["from"]] + [c["to"] for c in levels]
        for near, far in zip(levels, levels[1:]):  # contiguous, each starting at its predecessor's blend band
            assert far["from"] == pytest.approx(near["to"] - near["blend"], rel=1e-9)
            assert near["blend"] == pytest.approx(0.1 * (splits[near["index"] + 1] - splits[near["index"]]), rel=1e-6)
            assert far["texel_world"] > near["texel_world"]  # farther cascades, coarser texels
        assert levels[-1]["blend"] == 0.0
    shaders = addon.render.renderer.get_renderer().shaders
    assert "lit[suns=1,local=0,shadows=1,filter=1,cascaded=1,bands]" in shaders.compiled_names
    props.shadows.cascade_blend = 0.0  # no bands: their second lookup is compiled out
    addon.render_image(scene, 64, 48)
    assert "lit[suns=1,local=0,shadows=1,filter=1,cascaded=1]" in shaders.compiled_names
    assert all(c["blend"] == 0.0 for c in addon.last_frame_stats()["shadow_maps"][0]["cascades"])
    props.shadows.cascade_blend = 0.1
    addon.render_image(scene, 64, 48)
    addon.render_image(scene, 64, 48)  # nothing moved: the maps are re-used
    assert not addon.last_frame_stats()["shadow_maps"][0]["rendered"]
    assert addon.last_frame_stats()["shadow_maps"][0]["cascades"][0]["ms"] is None
    camera.location.x += 0.5  # the cascades follow the camera
    addon.render_image(scene, 64, 48)
    assert addon.last_frame_stats()["shadow_maps"][0]["rendered"]


def test_splits_follow_lambda_and_the_receivers_the_camera_sees(addon, scene, teapot_floor):
    """The practical split scheme between uniform (0) and logarithmic (1) splits; the range split is
    the camera's view clipped to the receivers: the far clip of 100 on a floor of 8 ends at the floor."""
    assert np.allclose(cascades.practical_splits(1.0, 16.0, 4, 0.0), [1, 4.75, 8.5, 12.25, 16])
    assert np.allclose(cascades.practical_splits(1.0, 16.0, 4, 1.0), [1, 2, 4, 8, 16])
    assert np.allclose(cascades.practical_splits(1.0, 16.0, 4, 0.5), [1, 3.375, 6.25, 10.125, 16])
    teapot_floor(8.0)
    scene.shaderdemo.shadows.cascade_lambda = 1.0
    addon.render_image(scene, 64, 48)
    levels = addon.last_frame_stats()["shadow_maps"][0]["cascades"]
    assert levels[-1]["to"] < 12.0  # the floor's far corner, seen from 5 units away: not the clip end
    ends = [levels[0]["from"]] + [c["to"] for c in levels]
    ratios = np.diff(np.log(ends))
    assert np.allclose(ratios, ratios[0], rtol=1e-6)  # logarithmic: equal ratios
    scene.shaderdemo.shadows.max_distance = 6.0  # sun shadows end 6 units from the camera
    addon.render_image(scene, 64, 48)
    assert addon.last_frame_stats()["shadow_maps"][0]["cascades"][-1]["to"] <= 6.0 + 1e-6


def test_frustum_slice_clipped_to_boxes_matches_dense_sampling(addon):
    """clip_boxes: the vertices of slice x box, against points sampled densely inside both."""
    projection = np.zeros((4, 4))  # 60 degree perspective, near 0.5, far 20
    f = 1 / np.tan(np.radians(30))
    projection[0, 0] = projection[1, 1] = f
    projection[2, 2], projection[2, 3], projection[3, 2] = -20.5 / 19.5, -2 * 20 * 0.5 / 19.5, -1.0
    camera = CameraView(view=np.eye(4), projection=projection, position=np.zeros(3), width=4, height=4)
    corners = cascades.frustum_slice(camera, 2.0, 6.0)
    assert np.allclose(-corners[[0, 2, 4, 6], 2], 2.0) and np.allclose(-corners[[1, 3, 5, 7], 2], 6.0)
    rng = np.random.default_rng(5)
    box_corners = np.array([[x, y, z] for x in (-0.5, 3.0) for y in (-1.0, 0.4) for z in (-4.0, -1.0)])
    rotation = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    tilted = (box_corners - [1, 0, -3]) @ rotation.T * 0.8 + [1, 0, -3]
    for box in (box_corners, tilted):
        points = cascades.clip_boxes(corners, cascades.solid_boxes(box[None]))
        low, high = points.min(axis=0) - 0.3, points.max(axis=0) + 0.3  # sample around what it found
        samples = rng.uniform(low, high, size=(400000, 3))
        depth = -samples[:, 2]
        in_slice = (depth >= 2) & (depth <= 6) & (np.abs(samples[:, 0]) <= depth / f) & \
            (np.abs(samples[:, 1]) <= depth / f)
        origin, edges = box[0], np.array([box[4] - box[0], box[2] - box[0], box[1] - box[0]])
        local = np.linalg.solve(edges.T, (samples - origin).T).T
        in_box = np.all((local >= 0) & (local <= 1), axis=1)
        both = samples[in_slice & in_box]
        assert len(both) > 1000
        assert np.all(both.min(axis=0) >= points.min(axis=0) - 1e-9)  # the vertices bound every point ...
        assert np.all(both.max(axis=0) <= points.max(axis=0) + 1e-9)
        assert np.abs(both.min(axis=0) - points.min(axis=0)).max() < 0.05  # ... and tightly
        assert np.abs(both.max(axis=0) - points.max(axis=0)).max() < 0.05
    assert len(cascades.clip_boxes(corners, cascades.solid_boxes((box_corners + [40, 0, 0])[None]))) == 0


def test_the_viewport_draws_the_same_cascades(addon, scene, teapot_floor):
    """The viewport path fits its cascades to its own view: the harness's redraw equals
    render_image(viewport=True) through the same camera."""
    teapot_floor(200.0)
    scene.shaderdemo.widgets.enabled = False
    viewport = Viewport(scene, 96, 72)
    try:
        drawn = viewport.draw()
        stats = addon.last_frame_stats()
        assert stats["purpose"] == "VIEWPORT" and len(stats["shadow_maps"][0]["cascades"]) == 4
        # draw_texture_2d resamples the frame at pixel centres: float rounding (measured up to 2e-5)
        assert np.abs(drawn - addon.render_image(scene, 96, 72, viewport=True)).max() <= 5e-5
    finally:
        viewport.free()


def test_the_inspector_colours_the_cascades_and_shows_each_map(addon, scene, teapot_floor):
    _teapot, key, _camera = teapot_floor(200.0)
    spot_data = bpy.data.lights.new("CascadeSpot", "SPOT")
    spot_data.use_shadow, spot_data.energy = True, 50.0
    spot = bpy.data.objects.new("CascadeSpot", spot_data)
    scene.collection.objects.link(spot)
    spot.location = (0.0, 0.0, 6.0)
    final = addon.render_image(scene, WIDTH, HEIGHT)
    stats = addon.last_frame_stats()
    assert {"SHADOW_MAP", "SHADOW_CASCADES"} <= set(stats["stages"])
    scene.shaderdemo.inspector.stage = "SHADOW_CASCADES"
    tinted = addon.render_image(scene, WIDTH, HEIGHT)
    assert addon.last_frame_stats()["passes"][-1] == "inspect"
    floor_rows = tinted[HEIGHT // 2:, WIDTH // 2]  # down the middle of the image, from the horizon to the camera
    red = (floor_rows[:, 0] > 1.5 * floor_rows[:, 1]) & (floor_rows[:, 0] > 1.5 * floor_rows[:, 2])
    assert red[-5:].all()  # the floor nearest the camera: cascade 0
    hues = {tuple(np.round(p[:3] / max(p[:3].max(), 1e-6), 1)) for p in tinted[5:HEIGHT // 2, :].reshape(-1, 4)}
    assert len(hues) >= 3  # farther cascades in their colours (a band is dithered between two: no blend hues)
    assert np.abs(tinted - final).max() > 0.2
    scene.shaderdemo.inspector.stage = "SHADOW_MAP"
    sun_atlas = addon.render_image(scene, 64, 64)
    quadrants = [sun_atlas[r:r + 32, c:c + 32, 0] for r in (0, 32) for c in (0, 32)]
    assert all(q.std() > 0.01 for q in quadrants)  # every cascade's tile holds depths
    scene.shaderdemo.inspector.shadow_map = 2
    spot_map = addon.render_image(scene, 64, 64)
    assert np.abs(spot_map - sun_atlas).max() > 0.1  # the second light's map
    assert key.name in addon.last_frame_stats()["shadow_maps"][0]["light"]


def test_flat_receivers_and_a_camera_that_sees_no_receiver(addon, scene):
    """An orthographic camera gets one map fitted to its view (a texel costs the same on screen at any
    distance: cascades would only split the map); a camera looking away from every receiver needs no
    sun map."""
    ortho_camera(scene, 6.0)
    box = cube(scene, size=1.0)
    box.location = (0.0, 0.0, 0.5)
    from helpers.scenes import floor
    floor(scene, half=12.0)  # 24 units across, 6 in view
    key = sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 0.8, shadow=True)
    addon.render_image(scene, 32, 32)
    (sun_map,) = addon.last_frame_stats()["shadow_maps"]
    assert scene.shaderdemo.shadows.cascade_count == 4 and len(sun_map["cascades"]) == 1
    assert sun_map["size"] == [2048, 2048] and sun_map["cascades"][0]["world_size"] < 12.0  # the view, not the floor
    scene.camera.rotation_euler = (np.pi, 0.0, 0.0)  # looking up, away from the floor and the cube
    addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert stats["shadow_maps"] == [] and "shadow_depth:Key" not in stats["passes"]
    assert key.data.use_shadow


def test_the_last_frame_panel_lists_the_cascades(addon, scene, teapot_floor):
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    _teapot, key, _camera = teapot_floor(50.0)
    addon.render_image(scene, 64, 48)
    labels = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats, scene)
    assert f"{key.name}: 4 cascades, 2048 x 2048, rendered" in labels
    rows = [label for label in labels if label.startswith("  ") and "casters" in label and label.endswith(" ms")]
    assert [row.split(":")[0].strip() for row in rows] == ["0", "1", "2", "3"]
    addon.render_image(scene, 64, 48)
    labels = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats, scene)
    assert f"{key.name}: 4 cascades, 2048 x 2048, re-used" in labels


def test_a_far_plane_at_infinity_keeps_the_sun_shadow(addon, scene, tmp_path):
    """Clip Start 1e-6 with Clip End 100 puts the far plane at infinity in Blender's float32 projection:
    the cascades end at the farthest receiver instead (the sun cast no shadow, silently, before) and
    split the view as with Clip Start 0.1; no RuntimeWarning on the way; F12 draws the same frame."""
    import warnings

    box = cube(scene, size=1.0)
    box.location = (0.0, 0.0, 0.5)
    from helpers.scenes import floor
    floor(scene, half=5.0)
    sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 0.8, shadow=True)
    camera = bpy.data.objects.new("FarCamera", bpy.data.cameras.new("FarCamera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    camera.location, camera.rotation_euler = (0.0, -6.0, 4.0), (np.radians(55.0), 0.0, 0.0)
    splits = {}
    for start in (0.1, 1e-6):
        camera.data.clip_start, camera.data.clip_end = start, 100.0
        scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 48, 100
        with warnings.catch_warnings():
            warnings.simplefilter("error", RuntimeWarning)
            image = addon.render_image(scene)
        assert np.isfinite(image).all()
        maps = addon.last_frame_stats()["shadow_maps"]
        assert len(maps) == 1 and len(maps[0]["cascades"]) == 4, start
        splits[start] = [(c["from"], c["to"]) for c in maps[0]["cascades"]]
        assert np.abs(render_to_exr(scene, tmp_path / f"{start}.exr") - image).max() <= 1e-6
        assert len(addon.last_frame_stats()["shadow_maps"]) == 1
    assert np.allclose(splits[1e-6], splits[0.1], rtol=1e-6)
