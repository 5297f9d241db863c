"""Demo scenes, the demo operator and the main job (render_all.py)."""

from __future__ import annotations

import json
import subprocess
import sys

import bpy
import numpy as np
from helpers.paths import REPO


def test_open_demo_operator_builds_once(addon):
    before = len(bpy.data.scenes)
    assert bpy.ops.shaderdemo.open_demo(demo="DIRECTIONAL_LIGHTS") == {"FINISHED"}
    assert bpy.ops.shaderdemo.open_demo(demo="DIRECTIONAL_LIGHTS") == {"FINISHED"}
    demo_scenes = [s for s in bpy.data.scenes if s.get("shaderdemo_demo") == "DIRECTIONAL_LIGHTS"]
    assert len(demo_scenes) == 1 and len(bpy.data.scenes) <= before + 1
    scene = demo_scenes[0]
    assert scene.render.engine == "SHADERDEMO"
    assert sum(1 for ob in scene.objects if ob.type == "LIGHT" and ob.data.type == "SUN") == 4
    image = addon.render_image(scene, 96, 54)
    centre, corner = image[27, 48, :3], image[0, 0, :3]
    assert centre.sum() > corner.sum() + 1.0
    # four coloured suns: the left and right sides of the sphere differ in hue
    left, right = image[27, 48 - 14, :3], image[27, 48 + 14, :3]
    assert left[0] > left[1] and right[1] > right[0]


def test_render_all_writes_images_sheet_and_timings(tmp_path):
    result = subprocess.run([sys.executable, str(REPO / "scripts" / "render_all.py"), "--out", str(tmp_path),
                             "--size", "64x36", "--frames", "2"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    for demo in ("directional_lights", "spot_light"):
        assert (tmp_path / f"{demo}.png").stat().st_size > 0
    assert (tmp_path / "contact_sheet.png").stat().st_size > 0
    timings = json.loads((tmp_path / "timings.json").read_text())
    demo = timings["demos"]["directional_lights"]
    assert demo["size"] == [64, 36] and demo["passes"] == ["lit_objects"] and demo["frames_timed"] == 2
    assert timings["demos"]["spot_light"]["passes"] == ["lit_objects", "light_widgets"]
    assert "llvmpipe" in timings["machine"]["gpu"] or timings["machine"]["gpu"]
    assert "directional_lights" in result.stdout and "frame ms" in result.stdout
    sheet = bpy.data.images.load(str(tmp_path / "contact_sheet.png"))
    try:
        count = len(timings["demos"])
        columns, rows = min(count, 4), -(-count // 4)
        assert tuple(sheet.size) == (columns * 64, rows * (36 + 28))  # up to 4 tiles a row, labels below
        pixels = np.empty(sheet.size[0] * sheet.size[1] * 4, np.float32)
        sheet.pixels.foreach_get(pixels)
        top_down = pixels.reshape(sheet.size[1], sheet.size[0], 4)[::-1]
        assert top_down[36:64, :64, 0].max() > 0.5  # the first tile's label text was drawn
    finally:
        bpy.data.images.remove(sheet)


def test_render_all_fails_with_one_line_reason(tmp_path):
    result = subprocess.run([sys.executable, str(REPO / "scripts" / "render_all.py"), "--out", str(tmp_path),
                             "--demos", "no_such_demo"], capture_output=True, text=True, timeout=300)
    assert result.returncode == 1
    errors = [line for line in result.stderr.splitlines() if line.startswith("render_all: error:")]
    assert len(errors) == 1 and "unknown demo 'no_such_demo'" in errors[0]


def test_spot_light_demo_aims_at_its_target(addon):
    scene = addon.demos.demo_scene("SPOT_LIGHT")
    spot = next(ob for ob in scene.objects if ob.type == "LIGHT")
    assert spot.data.type == "SPOT" and spot.constraints[0].type == "TRACK_TO"
    target = spot.constraints[0].target
    depsgraph = addon.blender.render_api.evaluated_depsgraph(scene)
    spot_eval = spot.evaluated_get(depsgraph)
    aim = -np.array(spot_eval.matrix_world.to_3x3().col[2])
    to_target = np.array(target.matrix_world.translation - spot_eval.matrix_world.translation)
    assert np.dot(aim, to_target / np.linalg.norm(to_target)) > 0.9999
    image = addon.render_image(scene, 96, 54)
    assert addon.last_frame_stats()["passes"][-2:] == ["lit_objects", "light_widgets"]
    assert image[..., :3].max() > 0.8 and np.median(image[..., 0]) < 0.5  # a bright pool in a dark scene


def test_render_all_stages_writes_each_stage_and_a_sheet(tmp_path):
    result = subprocess.run([sys.executable, str(REPO / "scripts" / "render_all.py"), "--out", str(tmp_path),
                             "--size", "48x27", "--frames", "1", "--demos", "shadows,blur", "--stages"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    shadows = {p.name for p in (tmp_path / "shadows").iterdir()}
    assert {"final.png", "scene_depth.png", "shadow_map.png", "contact_sheet.png"} <= shadows
    blur = {p.name for p in (tmp_path / "blur").iterdir()}
    assert {"blur_downscale.png", "blur_horizontal.png", "blur_vertical.png"} <= blur
    assert "shadow_map.png" not in blur  # only stages the frame produced


def test_accuracy_report_runs_in_a_small_configuration(tmp_path):
    """The report command end to end, small: the Markdown index and the plots exist (no timing asserted)."""
    result = subprocess.run([sys.executable, str(REPO / "benchmarks" / "accuracy" / "run.py"), "--out", str(tmp_path),
                             "--quick", "--frames", "1", "--size", "96x54"], capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    index = (tmp_path / "index.md").read_text()
    for heading in ("Lighting precision", "### Blur", "### Tessellation", "### Shadows", "### Sun cascades",
                    "### Outlines", "### Anti-aliasing", "Measured on:"):
        assert heading in index
    for plot_file in ("blur_accuracy.png", "tessellation_accuracy.png", "shadows_accuracy.png", "cascades_accuracy.png",
                      "outlines_accuracy.png", "antialiasing_accuracy.png"):
        assert (tmp_path / plot_file).stat().st_size > 1000


def test_every_demo_renders_the_same_through_f12(addon, tmp_path):
    """F12 (the render depsgraph: modifiers at render levels, a fresh evaluation) and render_image
    agree for every demo, with all its effects (shadows, blur, outlines, tessellation, widgets)."""
    for demo_id in addon.demos.DEMOS:
        scene = addon.demos.demo_scene(demo_id)
        scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = 64, 36, 100
        scene.render.filepath = str(tmp_path / f"{demo_id}.exr")
        settings = scene.render.image_settings
        settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
        bpy.ops.render.render(write_still=True, scene=scene.name)
        f12_passes = addon.last_frame_stats()["passes"]
        image = bpy.data.images.load(str(tmp_path / f"{demo_id}.exr"))
        pixels = np.empty(64 * 36 * 4, np.float32)
        image.pixels.foreach_get(pixels)
        bpy.data.images.remove(image)
        direct = addon.render_image(scene)
        assert np.isfinite(direct).all(), demo_id
        assert np.abs(pixels.reshape(36, 64, 4)[::-1] - direct).max() < 1e-5, demo_id
        assert [p for p in f12_passes if not p.startswith("shadow_depth")] == \
            [p for p in addon.last_frame_stats()["passes"] if not p.startswith("shadow_depth")], demo_id


def test_render_all_renders_the_shader_demo_scenes_of_a_blend_file(addon, tmp_path):
    blend = tmp_path / "cel.blend"
    scene = addon.demos.demo_scene("CEL")
    bpy.ops.wm.save_as_mainfile(filepath=str(blend), copy=True)
    result = subprocess.run([sys.executable, str(REPO / "scripts" / "render_all.py"), "--blend", str(blend),
                             "--out", str(tmp_path / "out"), "--size", "48x27", "--frames", "1"],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-2000:]
    timings = json.loads((tmp_path / "out" / "timings.json").read_text())["demos"]
    assert scene.name in timings  # every Shader Demo scene of the file, by its name
    assert timings[scene.name]["passes"] == ["cel_objects", "outline_hulls"]  # settings came through the file


def test_panels_and_operators_are_registered(addon):
    for name in ("VIEW3D_PT_shaderdemo_scene", "VIEW3D_PT_shaderdemo_object", "VIEW3D_PT_shaderdemo_light",
                 "VIEW3D_PT_shaderdemo_stats", "RENDER_PT_shaderdemo", "OBJECT_PT_shaderdemo",
                 "DATA_PT_shaderdemo_light"):
        assert hasattr(bpy.types, name), name
    assert "SHADERDEMO" in bpy.types.DATA_PT_light.COMPAT_ENGINES  # Blender's own light panel is shown
    assert hasattr(bpy.ops.shaderdemo, "open_demo")
