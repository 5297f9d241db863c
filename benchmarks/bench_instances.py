"""10 000 instances of one small mesh (an icosphere on each vertex of a 100 x 100 grid: the depsgraph's
instances, as Geometry Nodes' Instance on Points makes them), F12 wall clock and the surface pass, ours
(instanced draws, and per-object draws: draw/instancing.py's ENABLED off, where the checkout has it)
against Workbench (Render AA off and 8) in one process, and this checkout against another's (`--before
DIR`) in alternate processes, interleaved rounds; prints a table (median and spread, the draws an image
and the objects drawn by instanced draws), writes DIR/bench_instances.json.

    .venv/bin/python benchmarks/bench_instances.py [--before DIR] [--rounds 3] [--frames 3] [--size 480]
"""

from __future__ import annotations

import os
import statistics
import sys
import time

import checkouts  # benchmarks/ is the script's folder

CONFIGS = ("ours, 1 sample", "ours, 8 samples", "ours per object, 1 sample", "ours per object, 8 samples",
           "Workbench, AA off", "Workbench, 8 samples")
SIDE = 100


def build_scene(bpy, size: int):
    import bmesh
    import numpy as np

    scene = checkouts.camera_scene(bpy, "bench_instances", size, (0.0, -60.0, 50.0), (0.9, 0.0, 0.0))
    scene.render.resolution_y = size * 9 // 16
    scene.shaderdemo.light_units = "ORIGINAL"  # Lambert under the sun, as Workbench's studio light
    xs, ys = np.meshgrid(np.arange(SIDE) - SIDE / 2, np.arange(SIDE) - SIDE / 2)
    points = bpy.data.meshes.new("Points")
    points.from_pydata([(float(x), float(y), 0.0) for x, y in zip(xs.ravel(), ys.ravel())], [], [])
    field = bpy.data.objects.new("Field", points)
    field.instance_type = "VERTS"
    scene.collection.objects.link(field)
    mesh = bpy.data.meshes.new("Ico")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=2, radius=0.4)
    bm.to_mesh(mesh)
    bm.free()
    ico = bpy.data.objects.new("Ico", mesh)
    ico.parent = field
    scene.collection.objects.link(ico)
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", "SUN"))
    scene.collection.objects.link(sun)
    return scene


def f12_ms(bpy, scene, config: str, instancing=None) -> float:
    ours = config.startswith("ours")
    if instancing is not None:
        instancing.ENABLED = "per object" not in config
    scene.render.engine = "SHADERDEMO" if ours else "BLENDER_WORKBENCH"
    scene.shaderdemo.sampling.render_samples = 8 if "8" in config else 1
    scene.display.render_aa = "8" if "8" in config else "OFF"
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render()
    return (time.perf_counter() - start) * 1000.0


def run_one(repo: str, frames: int, size: int) -> dict:
    sys.path.insert(0, repo)
    import bpy

    import shaderdemo_addon as sd

    try:
        from shaderdemo_addon.draw import instancing
    except ImportError:  # a checkout from before instanced draws: its draws are per object
        instancing = None
    configs = [c for c in CONFIGS if instancing is not None or "per object" not in c]
    sd.register()
    sd.blender.gpu_context.ensure()
    scene = build_scene(bpy, size)
    times: dict[str, list] = {config: [] for config in configs}
    lit: dict[str, list] = {config: [] for config in configs if config.startswith("ours")}
    draws: dict[str, tuple] = {}
    for frame in range(frames + 1):  # frame 0: the warm-up
        for config in configs:
            ms = f12_ms(bpy, scene, config, instancing)
            if frame:
                times[config].append(ms)
                if config in lit:
                    stats = sd.last_frame_stats()
                    lit[config].append(stats["ms"].get("lit_objects", float("nan")))
                    draws[config] = (stats["draw_calls"], stats.get("instanced_objects", 0))
    objects = sd.last_frame_stats()["objects"]
    if instancing is not None:
        instancing.ENABLED = True
    sd.unregister()
    return {"objects": objects, **{config: {"f12_ms": statistics.median(times[config]),
                                            "lit_ms": statistics.median(lit[config]) if config in lit else None,
                                            "draws": draws.get(config)}
                                   for config in configs}}


def main(argv: list[str]) -> int:
    args = checkouts.arguments(__doc__, argv)
    if checkouts.print_child_result(run_one, args):
        return 0
    runs = checkouts.collect(__file__, args)
    print("\n| checkout | configuration | F12 ms: median of rounds | spread (min-max) | surface pass ms | "
          "draws an image | instanced objects |")
    print("|---|---|---|---|---|---|---|")
    table = {}
    for name, results in runs.items():
        for config in CONFIGS:
            if config not in results[0]:
                continue
            medians = [r[config]["f12_ms"] for r in results]
            lit = [r[config]["lit_ms"] for r in results if r[config]["lit_ms"] is not None]
            draws = results[-1][config]["draws"] or ("-", "-")
            table[f"{name} {config}"] = {"f12_ms": statistics.median(medians), "spread": [min(medians), max(medians)],
                                         "lit_ms": statistics.median(lit) if lit else None,
                                         "draws": results[-1][config]["draws"]}
            print(f"| {name} | {config} | {statistics.median(medians):.0f} | {min(medians):.0f}-{max(medians):.0f} | "
                  f"{f'{statistics.median(lit):.0f}' if lit else '-'} | {draws[0]} | {draws[1]} |")
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    checkouts.write_json(args, "bench_instances.json", {"runs": runs, "table": table})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
