"""F12 / bpy.ops.render.render and render_image are one path; bad input gets a clear answer."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from scene_helpers import BACKGROUND, cube, link, ortho_camera, sphere, sun


def lit_scene(scene):
    ortho_camera(scene, 3.0)
    sphere(scene, segments=48, rings=24, color=(0.9, 0.6, 0.3, 1.0))
    ob = cube(scene, size=0.8)
    ob.location = (0.9, 0.6, 0.5)
    ob.rotation_euler = (0.3, 0.4, 0.5)
    sun(scene, "Key", (1.0, 0.9, 0.8), (0.4, 0.3, 1.0), 0.8)
    sun(scene, "Fill", (0.2, 0.4, 1.0), (-1.0, 0.2, 0.3), 0.5)
    return ob


def render_to_exr(scene, path, as_active: bool = False) -> np.ndarray:
    """F12 through Blender's operator, written as 32-bit EXR and read back, row 0 at the top.
    Like a script, with the operator's scene= (which renders the active scene's frame), or
    `as_active`: with `scene` as the context scene, as the user's F12 of the scene on screen."""
    scene.render.filepath = str(path)
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    settings.exr_codec = "ZIP"  # Blender's default (a scene made by bpy.data.scenes.new starts at NONE)
    if as_active:
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(write_still=True)
    else:
        bpy.ops.render.render(write_still=True, scene=scene.name)
    return load_exr(path)


def load_exr(path) -> np.ndarray:
    image = bpy.data.images.load(str(path))
    try:
        width, height = image.size
        pixels = np.empty(width * height * 4, np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)[::-1]


def test_f12_equals_render_image(addon, scene, tmp_path):
    lit_scene(scene)
    scene.render.resolution_x, scene.render.resolution_y = 80, 60
    f12 = render_to_exr(scene, tmp_path / "f12.exr")
    stats_f12 = addon.last_frame_stats()
    direct = addon.render_image(scene)
    assert f12.shape == direct.shape == (60, 80, 4)
    assert np.abs(f12 - direct).max() <= 1e-6
    assert stats_f12["passes"] == addon.last_frame_stats()["passes"] == ["lit_objects"]
    assert np.abs(direct[..., :3] - BACKGROUND[:3]).max() > 0.2  # not a blank frame


def test_render_image_after_a_render_job_that_renders_a_second_scene(addon, scene):
    """A compositor Render Layers node of another scene makes one render job render two scenes;
    Blender 4.5 leaves Python without a GPU context after it. render_image must notice and get
    one again, with its cached shaders and meshes still good (same image)."""
    from shaderdemo_addon.core import compat

    lit_scene(scene)
    first = addon.render_image(scene, 32, 32)
    second = bpy.data.scenes.new("second_scene")
    job = bpy.data.scenes.new("compositing_job")
    try:
        for s in (second, job):
            s.render.engine = "BLENDER_WORKBENCH"
            s.render.resolution_x = s.render.resolution_y = 8
            s.camera = link(s, f"{s.name}_camera", bpy.data.cameras.new(f"{s.name}_camera"))
        job.render.use_compositing = True
        tree, output, restore = compat.compositor_tree(job, "two_scene_job")
        layers = tree.nodes.new("CompositorNodeRLayers")
        layers.scene = second
        tree.links.new(layers.outputs[0], output)
        bpy.ops.render.render(scene=job.name)
        again = addon.render_image(scene, 32, 32)
        restore()
    finally:
        for s in (second, job):
            camera = s.camera
            bpy.data.scenes.remove(s)
            bpy.data.cameras.remove(camera.data)
    assert np.array_equal(first, again)


def test_resolution_percentage_is_honoured(addon, scene, tmp_path):
    lit_scene(scene)
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 120, 80, 50
    assert render_to_exr(scene, tmp_path / "half.exr").shape == (40, 60, 4)
    assert addon.render_image(scene).shape == (40, 60, 4)


def test_animation_render_writes_each_frame(addon, scene, tmp_path):
    mover = lit_scene(scene)
    scene.render.resolution_x = scene.render.resolution_y = 32
    mover.location.x = -1.0
    mover.keyframe_insert("location", frame=1)
    mover.location.x = 1.0
    mover.keyframe_insert("location", frame=3)
    scene.frame_start, scene.frame_end = 1, 3
    scene.render.filepath = str(tmp_path / "frame_")
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth = "OPEN_EXR", "32"
    bpy.ops.render.render(animation=True, scene=scene.name)
    frames = [load_exr(tmp_path / f"frame_{n:04d}.exr") for n in (1, 2, 3)]
    assert not np.array_equal(frames[0], frames[2])
    scene.frame_set(3)
    # Regression: after an animation render Blender's cached GPU state was stale (depth test off).
    now = addon.render_image(scene)
    assert np.abs(now - frames[2]).max() <= 1e-6
    scene.frame_set(1)


def test_no_camera(addon, scene):
    sphere(scene, segments=8, rings=4)
    with pytest.raises(ValueError, match="no camera"):
        addon.render_image(scene)
    with pytest.raises(RuntimeError, match="camera"):
        bpy.ops.render.render(scene=scene.name)  # Blender itself refuses, with its own message


def test_camera_argument_must_be_a_camera(addon, scene):
    ortho_camera(scene)
    light = sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    with pytest.raises(ValueError, match="not a camera"):
        addon.render_image(scene, camera=light)


@pytest.mark.parametrize("width, height", [(0, 10), (10, -5), (2.5, 10), (10**6, 10)])
def test_bad_sizes_are_rejected(addon, scene, width, height):
    ortho_camera(scene)
    with pytest.raises(ValueError, match="width|height"):
        addon.render_image(scene, width, height)


def test_f12_beyond_texture_limit_reports_an_error(addon, scene):
    import gpu

    ortho_camera(scene)
    scene.render.resolution_x = gpu.capabilities.max_texture_size_get() + 16
    scene.render.resolution_y = 4
    with pytest.raises(RuntimeError, match="exceeds this GPU's texture limit"):
        bpy.ops.render.render(scene=scene.name)


def test_degenerate_meshes_are_skipped_and_counted(addon, scene):
    ortho_camera(scene, 3.0)
    good = sphere(scene, segments=16, rings=8)
    points = bpy.data.meshes.new("PointsOnly")
    points.from_pydata([(0, 0, 0), (1, 0, 0)], [], [])
    link(scene, "PointsOnly", points)
    loose = bpy.data.meshes.new("LooseEdges")
    loose.from_pydata([(0, 0, 1), (1, 1, 1)], [(0, 1)], [])
    link(scene, "LooseEdges", loose)
    broken = bpy.data.meshes.new("NaNCoords")
    broken.from_pydata([(0, 0, 0), (1, 0, 0), (1, 1, 0), (math.nan, 0, 0), (0, math.inf, 0), (0, 1, 0)], [],
                       [(0, 1, 2), (3, 4, 5)])
    link(scene, "NaNCoords", broken)
    empty = bpy.data.meshes.new("Empty")
    link(scene, "Empty", empty)
    sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    image = addon.render_image(scene, 48, 48)
    stats = addon.last_frame_stats()
    reasons = {s["object"]: s["reason"] for s in stats["skipped"]}
    assert set(reasons) == {"PointsOnly", "LooseEdges", "NaNCoords", "Empty"}
    assert "NaN" in reasons["NaNCoords"] and "wireframe" in reasons["LooseEdges"]
    assert np.isfinite(image).all()
    assert image[24, 24, 0] > 0.5  # the good sphere still draws
    assert good.name not in reasons
    scene.shaderdemo.wireframe.enabled = True
    assert np.isfinite(addon.render_image(scene, 48, 48)).all()
    assert "wireframe" in addon.last_frame_stats()["passes"]


def test_degenerate_sun_is_ignored_with_a_warning(addon, scene):
    ortho_camera(scene)
    sphere(scene, segments=16, rings=8)
    sun(scene, "Flat", (1, 1, 1), (0, 0, 1)).scale = (0, 0, 0)
    image = addon.render_image(scene, 16, 16)
    stats = addon.last_frame_stats()
    assert stats["suns"] == 0 and any("Flat" in w for w in stats["warnings"])
    assert image[8, 8, 0] == pytest.approx(0.2 * 0.8, abs=1e-5)


def test_extreme_light_values_stay_finite(addon, scene):
    ortho_camera(scene)
    sphere(scene, segments=16, rings=8)
    scene.shaderdemo.saturate = False
    sun(scene, "Huge", (1, 1, 1), (0, 0, 1), 1e30)
    sun(scene, "Tiny", (1, 1, 1), (1, 0, 0), 1e-30)
    image = addon.render_image(scene, 16, 16)
    assert np.isfinite(image).all() and image.max() > 1e5


def test_viewport_matrices_draw_the_same_frame(addon, scene):
    """view_draw's camera comes from the region's view and window matrices; with the camera's
    own matrices it must give the F12 frame (the draw to screen itself needs a window)."""
    from types import SimpleNamespace

    from shaderdemo_addon.blender.engine import viewport_camera
    from shaderdemo_addon.blender.render_api import evaluated_depsgraph
    from shaderdemo_addon.draw.frame_graph import read_pixels
    from shaderdemo_addon.render.renderer import get_renderer

    lit_scene(scene)
    scene.shaderdemo.widgets.enabled = False  # the viewport's light widgets are tested on their own
    expected = addon.render_image(scene, 40, 30)
    depsgraph = evaluated_depsgraph(scene)
    camera = scene.camera.evaluated_get(depsgraph)
    region = SimpleNamespace(width=40, height=30)
    region_3d = SimpleNamespace(view_matrix=camera.matrix_world.inverted(),
                                window_matrix=camera.calc_matrix_camera(depsgraph, x=40, y=30))
    renderer = get_renderer()
    texture, stats = renderer.render(depsgraph, viewport_camera(region, region_3d), "VIEWPORT")
    assert stats["purpose"] == "VIEWPORT"
    assert np.abs(read_pixels(texture)[::-1] - expected).max() <= 1e-6


def test_collection_instances_are_drawn(addon, scene):
    ortho_camera(scene, 4.0)
    source = bpy.data.collections.new("Props")
    ball = sphere(scene, name="Prop", segments=16, rings=8)
    scene.collection.objects.unlink(ball)
    source.objects.link(ball)
    for x in (-1.2, 1.2):
        empty = link(scene, f"Instance{x}", None)
        empty.instance_type = "COLLECTION"
        empty.instance_collection = source
        empty.location.x = x
    image = addon.render_image(scene, 64, 32)
    stats = addon.last_frame_stats()
    assert stats["objects"] == 2 and stats["extracted"] == ["Prop"]  # one mesh, two instances
    assert image[16, 16, 0] > 0.15 and image[16, 48, 0] > 0.15 and np.allclose(image[16, 32], BACKGROUND)
    bpy.data.objects.remove(ball)
    bpy.data.collections.remove(source)


def test_animated_settings_render_per_frame(addon, scene, tmp_path):
    lit_scene(scene)
    scene.render.resolution_x = scene.render.resolution_y = 16
    props = scene.shaderdemo
    props.background_color = (0.0, 0.0, 0.0, 1.0)
    props.keyframe_insert("background_color", frame=1)
    props.background_color = (1.0, 0.0, 0.0, 1.0)
    props.keyframe_insert("background_color", frame=2)
    scene.frame_start, scene.frame_end = 1, 2
    scene.render.filepath = str(tmp_path / "bg_")
    scene.render.image_settings.file_format, scene.render.image_settings.color_depth = "OPEN_EXR", "32"
    bpy.ops.render.render(animation=True, scene=scene.name)
    assert load_exr(tmp_path / "bg_0001.exr")[0, 0, 0] == 0.0
    assert load_exr(tmp_path / "bg_0002.exr")[0, 0, 0] == 1.0
    scene.animation_data_clear()


def test_hidden_objects_follow_blender_visibility(addon, scene):
    from shaderdemo_addon.blender.engine import viewport_camera
    from shaderdemo_addon.blender.render_api import evaluated_depsgraph
    from shaderdemo_addon.render.renderer import get_renderer
    from types import SimpleNamespace

    ortho_camera(scene, 3.0)
    shown = sphere(scene, name="Shown", segments=16, rings=8)
    render_hidden = cube(scene, name="NotRendered")
    render_hidden.hide_render = True
    addon.render_image(scene, 16, 16)
    assert addon.last_frame_stats()["objects"] == 1

    depsgraph = evaluated_depsgraph(scene)
    camera = scene.camera.evaluated_get(depsgraph)
    region_3d = SimpleNamespace(view_matrix=camera.matrix_world.inverted(),
                                window_matrix=camera.calc_matrix_camera(depsgraph, x=16, y=16))
    view = viewport_camera(SimpleNamespace(width=16, height=16), region_3d)
    get_renderer().render(depsgraph, view, "VIEWPORT")
    assert addon.last_frame_stats()["objects"] == 2  # hide_render does not hide in the viewport
    shown.hide_set(True, view_layer=scene.view_layers[0])
    get_renderer().render(evaluated_depsgraph(scene), view, "VIEWPORT")
    assert addon.last_frame_stats()["objects"] == 1
