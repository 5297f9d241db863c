"""Render-paths benchmark: steady F12, animation frames and render_image side by side, in one run.

    .venv/bin/python benchmarks/bench_render_paths.py [--out DIR] [--rounds N] [--frames N] [--size WxH]

Two scenes (the render-paths issue's): a ~70k-triangle scene (a cel-shaded, hull-outlined
sphere, a PN-tessellated ico sphere, a floor, one shadow-casting sun) and a 1M-vertex grid
whose only motion is our wave. Per scene:
- cold first frame (`bpy.ops.render.render` with every cache of scene data dropped) and its
  split, each part timed on its own on the same meshes: extraction, hull welding, upload,
  tessellation, shader compilation (the scene's first F12 minus the cold one), the passes;
- steady F12 (`bpy.ops.render.render`, nothing changed since the last one; and with
  write_still, which saves the frame through the view transform as every -a frame does), steady
  `render_image` (the same render pipeline) and steady `render_image(viewport=True)` (our
  renderer alone on the view-layer depsgraph: no render pipeline), in interleaved rounds;
- animation frames 2+ (`bpy.ops.render.render(animation=True)`, render_pre to render_post,
  which holds the frame change, the render and the file write).
Wall-clock medians with the min-max spread; the ratios divide medians of the same run.
Prints a table and writes DIR/bench_render_paths.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon import demos
from shaderdemo_addon.draw.mesh_buffers import upload_mesh  # noqa: E402
from shaderdemo_addon.scene import mesh_cache  # noqa: E402
from shaderdemo_addon.scene.mesh_read import extract_mesh  # noqa: E402
from shaderdemo_addon.blender.render_api import evaluated_depsgraph  # noqa: E402
from shaderdemo_addon.render.renderer import get_renderer  # noqa: E402


def new_scene(name: str, width: int, height: int):
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    scene.shaderdemo.widgets.enabled = False  # the viewport variant draws what F12 draws
    scene.render.filepath = str(Path(tempfile.mkdtemp()) / "frame_")
    scene.render.image_settings.file_format = "BMP"  # the cheapest to write: -a must write files
    return scene


def cel_tess_shadow_scene(width: int, height: int):
    """~70k triangles: cel + outline, tessellation, a floor, one shadowed sun."""
    scene = new_scene("bench_paths_70k", width, height)
    demos.add_camera(scene, (0.0, -6.0, 4.0))
    ball = demos.add_uv_sphere(scene, "CelSphere", radius=1.0, segments=192, rings=96, color=(0.9, 0.5, 0.3, 1.0))
    ball.location = (-1.2, 0.0, 1.0)
    ball.shaderdemo.shading_model, ball.shaderdemo.outline.enabled = "CEL", True
    ico = demos.add_icosphere(scene, "Tessellated", subdivisions=5)
    ico.location = (1.3, 0.0, 1.0)
    ico.shaderdemo.tessellation.enabled, ico.shaderdemo.tessellation.surface = True, "PN"
    ico.shaderdemo.tessellation.edge_factor = ico.shaderdemo.tessellation.inside_factor = 2.5
    demos.add_plane(scene, "Floor", size=8.0)
    demos.add_sun(scene, "Sun", (1.0, 1.0, 1.0), (0.4, -0.3, 1.0), 1.0, shadow=True)
    return scene


def waving_grid_scene(width: int, height: int, cuts: int = 1000):
    """A 1M-vertex grid waving in our vertex shader: the only motion is a uniform."""
    scene = new_scene("bench_paths_wave", width, height)
    demos.add_camera(scene, (0.0, -4.0, 4.0))
    grid = demos.add_plane(scene, "grid", size=4.0, subdivisions=cuts - 2)  # cuts x cuts vertices
    grid.shaderdemo.wave.enabled = True
    demos.add_sun(scene, "Sun", (1.0, 1.0, 1.0), (0.3, -0.2, 1.0), 1.0, shadow=False)
    return scene


def f12(scene, write_still: bool = False) -> float:
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=write_still)
    return (time.perf_counter() - start) * 1000.0


def timed(function) -> float:
    start = time.perf_counter()
    function()
    return (time.perf_counter() - start) * 1000.0


def animation_frames(scene, frames: int) -> tuple[list[float], list[dict]]:
    """Per-frame render_pre -> render_post milliseconds, and each frame's stats."""
    times, stats, started = [], [], []
    scene.frame_start, scene.frame_end = 1, frames

    def pre(*_args):
        started.append(time.perf_counter())

    def post(*_args):
        times.append((time.perf_counter() - started[-1]) * 1000.0)
        stats.append(sd.last_frame_stats())

    bpy.app.handlers.render_pre.append(pre)
    bpy.app.handlers.render_post.append(post)
    try:
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(animation=True)
    finally:
        bpy.app.handlers.render_pre.remove(pre)
        bpy.app.handlers.render_post.remove(post)
    scene.frame_set(1)
    return times, stats


def cold_split(scene) -> dict:
    """The scene's first F12 (its shaders compile), a cold F12 (every cache of scene data
    dropped, shaders compiled) and the parts of its static work, each timed on the same meshes."""
    first_ms = f12(scene)
    compiled = sd.last_frame_stats()["shaders_compiled"]
    get_renderer().forget_scene_data()
    cold_ms = f12(scene)
    cold_stats = sd.last_frame_stats()
    depsgraph = evaluated_depsgraph(scene)
    parts = {"extract": 0.0, "weld": 0.0, "upload": 0.0, "tessellate": 0.0}
    for ob in scene.objects:
        if ob.type != "MESH":
            continue
        evaluated = ob.evaluated_get(depsgraph)
        mesh = evaluated.to_mesh()
        start = time.perf_counter()
        arrays = extract_mesh(mesh)
        parts["extract"] += (time.perf_counter() - start) * 1000.0
        evaluated.to_mesh_clear()
        settings = ob.shaderdemo
        if settings.outline.enabled or (settings.tessellation.enabled and settings.tessellation.surface != "FLAT"):
            parts["weld"] += timed(arrays.smooth_corner_normals)
        if settings.tessellation.enabled:
            start = time.perf_counter()
            arrays = mesh_cache.tessellated_arrays(arrays, (settings.tessellation.edge_factor, settings.tessellation.inside_factor,
                                                            settings.tessellation.partitioning, settings.tessellation.surface))
            parts["tessellate"] += (time.perf_counter() - start) * 1000.0
        parts["upload"] += timed(lambda: upload_mesh(arrays))
    parts["compile"] = first_ms - cold_ms
    parts["passes"] = sum(cold_stats["ms"].values())
    return {"cold_f12_ms": cold_ms, "first_f12_ms": first_ms, "shaders_compiled": len(compiled),
            "triangles": cold_stats["triangles"], "split_ms": parts}


def summary(values: list[float]) -> dict:
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def measure(scene, rounds: int, frames: int) -> dict:
    result = {"scene": scene.name, **cold_split(scene)}
    f12(scene)  # warm
    steady = {"f12": [], "f12_write_still": [], "render_image": [], "render_image_viewport": []}
    for _ in range(rounds):  # interleaved: a slow spell of the machine slows all of them
        steady["f12"].append(f12(scene))
        steady["f12_write_still"].append(f12(scene, write_still=True))  # what -a does per frame too
        steady["render_image"].append(timed(lambda: sd.render_image(scene)))
        steady["render_image_viewport"].append(timed(lambda: sd.render_image(scene, viewport=True)))
    frame_ms, frame_stats = animation_frames(scene, frames)
    steady["animation_frames_2+"] = frame_ms[1:]
    result["steady_ms"] = {k: summary(v) for k, v in steady.items()}
    result["animation_static_work"] = [{k: s[k] for k in ("extracted", "uploaded", "tessellated")}
                                       | {"shadow_maps_rendered": sum(m["rendered"] for m in s["shadow_maps"])}
                                       for s in frame_stats[1:]]
    base = result["steady_ms"]["render_image_viewport"]["median"]
    result["ratio_to_render_image_viewport"] = {k: v["median"] / base for k, v in result["steady_ms"].items()}
    return result


def print_table(results: list[dict]) -> None:
    print(f"\n{'scene':18s} {'path':24s} {'median ms':>10s} {'min-max':>17s} {'x viewport':>10s}")
    for r in results:
        for path, s in r["steady_ms"].items():
            ratio = r["ratio_to_render_image_viewport"][path]
            print(f"{r['scene']:18s} {path:24s} {s['median']:10.1f} {s['min']:8.1f}-{s['max']:<8.1f} {ratio:10.2f}")
        split = ", ".join(f"{k} {v:.1f}" for k, v in r["split_ms"].items())
        print(f"{r['scene']:18s} {'cold F12':24s} {r['cold_f12_ms']:10.1f}   (first F12, {r['shaders_compiled']} "
              f"shaders compiled: {r['first_f12_ms']:.1f}; split ms: {split}; {r['triangles']:,} triangles)")
        work = r["animation_static_work"]
        print(f"{'':18s} animation frames 2+ static work: "
              f"{'none' if all(not any(w.values()) for w in work) else work}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default="out")
    parser.add_argument("--rounds", type=int, default=7)
    parser.add_argument("--frames", type=int, default=6)
    parser.add_argument("--size", default="960x540")
    args = parser.parse_args()
    width, height = (int(v) for v in args.size.lower().split("x"))
    sd.register()
    try:
        sd.blender.gpu_context.ensure()
        results = [measure(build(width, height), args.rounds, args.frames)
                   for build in (cel_tess_shadow_scene, waving_grid_scene)]
        print_table(results)
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "bench_render_paths.json").write_text(json.dumps(
            {"size": [width, height], "rounds": args.rounds, "frames": args.frames, "results": results}, indent=2))
        print(f"\nwrote {out / 'bench_render_paths.json'}")
    finally:
        sd.unregister()


if __name__ == "__main__":
    main()
