"""Wave benchmark: our vertex-shader wave against Blender's Wave modifier, in one run.

    .venv/bin/python benchmarks/bench_wave.py [--out DIR] [--frames N] [--size PX] [--grids 100,316,1000]

Per grid (cuts x cuts vertices: about 10k, 100k, 1M) and per frame step, the median of:
- CPU, ours: scene.frame_set + the frame's CPU work in our renderer (snapshot, uniforms);
  the mesh is not re-read or re-uploaded, only the wave's phase uniform changes.
- CPU, wave only: what the wave itself adds per frame (phase + the object's uniform block).
- CPU, modifier: scene.frame_set with a Wave modifier (the depsgraph re-evaluates it).
- whole frame, ours: frame_set + render_image (draw, GPU sync, read-back).
- whole frame, modifier path: frame_set + our renderer re-extracting and re-uploading
  the modified mesh + the same draw and read-back (our wave off).
Prints a table and writes DIR/bench_wave.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402  (bpy first: it makes bmesh importable)
import bmesh  # noqa: E402
import numpy as np  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.blender.render_api import evaluated_depsgraph  # noqa: E402
from shaderdemo_addon.render.renderer import get_renderer  # noqa: E402
from shaderdemo_addon.effects import EFFECTS  # noqa: E402
from shaderdemo_addon.render.frame_plan import FramePlan  # noqa: E402
from shaderdemo_addon.scene.camera import camera_view_from_object  # noqa: E402
from shaderdemo_addon.scene.snapshot import build_snapshot  # noqa: E402


def build_scene(cuts: int, use_modifier: bool):
    scene = bpy.data.scenes.new(f"bench_wave_{cuts}_{'modifier' if use_modifier else 'ours'}")
    scene.render.engine = "SHADERDEMO"
    mesh = bpy.data.meshes.new("grid")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=cuts - 1, y_segments=cuts - 1, size=2.0)
    bm.to_mesh(mesh)
    bm.free()
    grid = bpy.data.objects.new("grid", mesh)
    scene.collection.objects.link(grid)
    if use_modifier:
        modifier = grid.modifiers.new("Wave", "WAVE")
        modifier.height, modifier.width, modifier.speed = 0.2, 1.0, 0.05
    else:
        grid.shaderdemo.wave.enabled = True
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    scene.collection.objects.link(camera)
    camera.location = (0.0, -4.0, 4.0)
    camera.rotation_euler = (0.785, 0.0, 0.0)
    scene.camera = camera
    sun_data = bpy.data.lights.new("sun", "SUN")
    sun_data.use_shadow = False  # the wave alone is measured
    sun = bpy.data.objects.new("sun", sun_data)
    scene.collection.objects.link(sun)
    return scene, grid


def cpu_frame_ours(scene, frame: int, size: int) -> float:
    start = time.perf_counter()
    scene.frame_set(frame)
    depsgraph = evaluated_depsgraph(scene)
    camera = camera_view_from_object(depsgraph, scene.camera.evaluated_get(depsgraph), size, size)
    renderer = get_renderer()
    snapshot = build_snapshot(depsgraph, camera, renderer.meshes, "RENDER", EFFECTS)
    renderer._frame_resources(snapshot, FramePlan())
    return (time.perf_counter() - start) * 1000.0


def cpu_frame_modifier(scene, grid, frame: int) -> float:
    start = time.perf_counter()
    scene.frame_set(frame)
    depsgraph = evaluated_depsgraph(scene)
    _ = len(grid.evaluated_get(depsgraph).data.vertices)  # the evaluated (waved) mesh exists
    return (time.perf_counter() - start) * 1000.0


def cpu_wave_only(grid, frame: int) -> float:
    from shaderdemo_addon.draw.composition import composition
    from shaderdemo_addon.draw.frame_data import pack_object_data
    from shaderdemo_addon.effects.wave import wave_uniform
    from shaderdemo_addon.scene.snapshot import normal_matrix

    model = np.array(grid.matrix_world)
    start = time.perf_counter()
    effects = composition().block({"wave": wave_uniform(grid.shaderdemo, frame / 24.0)})
    pack_object_data(model, normal_matrix(model), effect_data=effects)
    return (time.perf_counter() - start) * 1000.0


def whole_frame(scene, frame: int, size: int) -> float:
    start = time.perf_counter()
    scene.frame_set(frame)
    sd.render_image(scene, size, size)
    return (time.perf_counter() - start) * 1000.0


def median_over_frames(function, frames: int) -> float:
    function(1)  # warm-up: extraction, upload, shader compile
    return statistics.median(function(f) for f in range(2, frames + 2))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--frames", type=int, default=30)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--grids", default="100,316,1000")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    import gpu

    rows = []
    for cuts in (int(c) for c in args.grids.split(",")):
        ours_scene, ours_grid = build_scene(cuts, use_modifier=False)
        modifier_scene, modifier_grid = build_scene(cuts, use_modifier=True)
        row = {
            "vertices": cuts * cuts,
            "cpu_ms_ours": median_over_frames(lambda f: cpu_frame_ours(ours_scene, f, args.size), args.frames),
            "cpu_ms_wave_only": median_over_frames(lambda f: cpu_wave_only(ours_grid, f), args.frames),
            "cpu_ms_modifier": median_over_frames(lambda f: cpu_frame_modifier(modifier_scene, modifier_grid, f),
                                                  args.frames),
            "frame_ms_ours": median_over_frames(lambda f: whole_frame(ours_scene, f, args.size), args.frames),
        }
        row["frame_ms_modifier_path"] = median_over_frames(lambda f: whole_frame(modifier_scene, f, args.size),
                                                           args.frames)
        assert sd.last_frame_stats()["extracted"] == [modifier_grid.name], "the modifier path re-extracts per frame"
        row["cpu_ratio"] = row["cpu_ms_modifier"] / row["cpu_ms_ours"]
        row["cpu_ratio_wave_only"] = row["cpu_ms_modifier"] / row["cpu_ms_wave_only"]
        row["frame_ratio"] = row["frame_ms_modifier_path"] / row["frame_ms_ours"]
        rows.append(row)
        print(f"  {row['vertices']:>9,} vertices done", flush=True)
    header = ("vertices", "CPU ours ms (whole frame's CPU)", "CPU wave only ms", "CPU Wave modifier ms",
              "ratio (whole / wave only)", "frame ours ms", "frame modifier path ms", "ratio")
    print(f"\nWave, {args.size}x{args.size}, median of {args.frames} frames, {gpu.platform.renderer_get()}")
    print(" | ".join(header))
    print(" | ".join("---" for _ in header))
    for r in rows:
        print(f"{r['vertices']:,} | {r['cpu_ms_ours']:.3f} | {r['cpu_ms_wave_only']:.4f} | {r['cpu_ms_modifier']:.2f} | "
              f"{r['cpu_ratio']:.0f}x / {r['cpu_ratio_wave_only']:.0f}x | "
              f"{r['frame_ms_ours']:.1f} | {r['frame_ms_modifier_path']:.1f} | {r['frame_ratio']:.1f}x")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = {"size": args.size, "frames": args.frames, "gpu": gpu.platform.renderer_get(), "rows": rows}
    (out / "bench_wave.json").write_text(json.dumps(result, indent=2))
    print(f"wrote {out / 'bench_wave.json'}")
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
