"""F12 at 1, 8 and 16 samples next to Workbench with Render AA off and at 8 samples, on one user-like scene.

    .venv/bin/python benchmarks/bench_samples.py [--size 960x540] [--repeats 3] [--out DIR]

The scene (no demo has it): a subdivided Suzanne (~63k triangles, Cel with a hull outline) on a
floor, three suns (one shadowed) and a spot. Every configuration is an F12 (`bpy.ops.render.render`,
wall clock), after one warm-up each, interleaved round by round so that the machine's load shifts
hit all alike; medians and spread (min-max) of --repeats rounds. Then where a sample's time goes:
our passes' milliseconds per run at 8 samples (`ms` / `pass_runs` of the stats). Prints tables and
writes DIR/bench_samples.json.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402  (first: it makes bmesh importable)
import bmesh  # noqa: E402

import shaderdemo_addon as sd  # noqa: E402


def add_suzanne(scene, levels: int = 3, location=(0.0, 0.0, 1.0)):
    """A smooth Suzanne subdivided `levels` times (3: 63k triangles), Cel with a hull outline."""
    mesh = bpy.data.meshes.new("Suzanne")
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    monkey = bpy.data.objects.new("Suzanne", mesh)
    scene.collection.objects.link(monkey)
    subdivision = monkey.modifiers.new("Subdivision", "SUBSURF")
    subdivision.levels = subdivision.render_levels = levels
    monkey.location = location
    monkey.rotation_euler = (math.radians(-20.0), 0.0, math.radians(20.0))
    look = bpy.data.materials.new("Skin")
    look.diffuse_color = (0.8, 0.55, 0.3, 1.0)
    mesh.materials.append(look)
    monkey.shaderdemo.shading_model = "CEL"
    monkey.shaderdemo.outline.enabled = True
    return monkey


def build_scene(width: int, height: int):
    scene = bpy.data.scenes.new("bench_samples")
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    add_suzanne(scene)
    floor_mesh = bpy.data.meshes.new("Floor")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=4.0)
    bm.to_mesh(floor_mesh)
    bm.free()
    floor = bpy.data.objects.new("Floor", floor_mesh)
    scene.collection.objects.link(floor)
    for name, energy, rotation, shadow in (("Key", 3.0, (40, 0, 30), True), ("Fill", 1.0, (60, 0, -120), False),
                                           ("Rim", 1.0, (70, 0, 160), False)):
        data = bpy.data.lights.new(name, "SUN")
        data.energy, data.use_shadow = energy, shadow
        light = bpy.data.objects.new(name, data)
        light.rotation_euler = tuple(math.radians(a) for a in rotation)
        scene.collection.objects.link(light)
    spot_data = bpy.data.lights.new("Spot", "SPOT")
    spot_data.energy, spot_data.use_shadow = 500.0, False
    spot = bpy.data.objects.new("Spot", spot_data)
    spot.location = (2.5, -2.5, 4.0)
    spot.rotation_euler = (math.radians(40), 0.0, math.radians(45))
    scene.collection.objects.link(spot)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location = (0.0, -6.0, 2.6)
    camera.rotation_euler = (math.radians(72.0), 0.0, 0.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    world = bpy.data.worlds.new("World")
    world.color = (0.05, 0.05, 0.05)
    scene.world = world
    scene.display.shading.show_object_outline = True  # Workbench's nearest to our outline
    scene.display.shading.show_shadows = True
    return scene


CONFIGS = (("ours, 1 sample", "SHADERDEMO", 1), ("ours, 8 samples", "SHADERDEMO", 8),
           ("ours, 16 samples", "SHADERDEMO", 16), ("Workbench, Render AA off", "BLENDER_WORKBENCH", "OFF"),
           ("Workbench, 8 samples", "BLENDER_WORKBENCH", "8"))


def f12_ms(scene, engine: str, samples) -> float:
    scene.render.engine = engine
    if engine == "SHADERDEMO":
        scene.shaderdemo.sampling.render_samples = samples
    else:
        scene.display.render_aa = samples
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render()
    return (time.perf_counter() - start) * 1000.0


def pass_profile(scene) -> dict:
    """ms per run of each of our passes at 8 samples, and the sampling's own costs."""
    f12_ms(scene, "SHADERDEMO", 8)
    stats = sd.last_frame_stats()
    runs = stats["pass_runs"]
    per_run = {name: stats["ms"][name] / runs.get(name, 1) for name in stats["ms"]}
    return {"per_run_ms": per_run, "runs": runs, "sample_ms": stats["sample_ms"], "total_ms": stats["total_ms"],
            "triangles": stats["triangles"]}


CURVE_SAMPLES = (1, 2, 4, 8, 16, 32)
CURVE_REFERENCE = 128


def edge_pixels(reference):
    """Where `reference` changes by more than 0.05 within the 3 x 3 pixels around a pixel (silhouettes,
    outline and band edges, shadow borders): the pixels an edge-error RMSE is taken on."""
    import numpy as np

    height, width = reference.shape[:2]
    padded = np.pad(reference[..., :3], ((1, 1), (1, 1), (0, 0)), mode="edge")
    windows = np.stack([padded[dy:dy + height, dx:dx + width] for dy in range(3) for dx in range(3)])
    return (windows.max(axis=0) - windows.min(axis=0)).max(axis=-1) > 0.05


def error_curve(scene, width: int, height: int) -> list[dict]:
    """Edge error (RMSE of RGB on edge pixels against 128 samples) and F12 ms of each sample count, on the
    same scene at a smaller size. Edge pixels: where the reference changes by more than 0.05 within
    the 3 x 3 pixels around (silhouettes, outline and band edges, shadow borders)."""
    import numpy as np

    def image(samples):
        scene.shaderdemo.sampling.render_samples = samples
        start = time.perf_counter()
        result = sd.render_image(scene, width, height)
        return result, (time.perf_counter() - start) * 1000.0

    reference, _ = image(CURVE_REFERENCE)
    edges = edge_pixels(reference)
    rows = []
    for samples in CURVE_SAMPLES:
        result, ms = image(samples)
        error = float(np.sqrt(np.mean((result[edges][:, :3] - reference[edges][:, :3]) ** 2)))
        rows.append({"samples": samples, "edge_rmse": error, "ms": ms})
    for row in rows:
        row["relative"] = row["edge_rmse"] / rows[0]["edge_rmse"]
    print(f"\nEdge error against {CURVE_REFERENCE} samples at {width}x{height} ({int(edges.sum())} edge pixels)")
    print("| samples | edge RMSE | of 1 sample's | ms |")
    print("|---|---|---|---|")
    for row in rows:
        print(f"| {row['samples']} | {row['edge_rmse']:.4f} | {row['relative']:.2f} | {row['ms']:.0f} |")
    return rows


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--curve-size", default="240x135", help="size of the edge-error curve ('' to skip)")
    args = parser.parse_args(argv)
    width, height = (int(v) for v in args.size.lower().split("x"))
    sd.register()
    sd.blender.gpu_context.ensure()
    import gpu

    scene = build_scene(width, height)
    times = {label: [] for label, _, _ in CONFIGS}
    for label, engine, samples in CONFIGS:  # warm-up: shaders, caches, Workbench's first frame
        f12_ms(scene, engine, samples)
    for _ in range(args.repeats):
        for label, engine, samples in CONFIGS:
            times[label].append(f12_ms(scene, engine, samples))
            print(f"  {label:26} {times[label][-1]:8.1f} ms", flush=True)
    profile = pass_profile(scene)
    scene.render.engine = "SHADERDEMO"
    curve = error_curve(scene, *(int(v) for v in args.curve_size.lower().split("x"))) if args.curve_size else []
    rows = [{"config": label, "median_ms": statistics.median(values), "min_ms": min(values), "max_ms": max(values),
             "runs_ms": values} for label, values in times.items()]
    by = {r["config"]: r["median_ms"] for r in rows}
    print(f"\nF12 at {width}x{height}, {profile['triangles']:,} "
          f"triangles drawn an image (every pass once: surfaces, hulls, shadow maps), median of {args.repeats} interleaved (spread min-max), {gpu.platform.renderer_get()}")
    print("| configuration | F12 ms | spread | vs Workbench at equal samples |")
    print("|---|---|---|---|")
    peers = {"ours, 1 sample": "Workbench, Render AA off", "ours, 8 samples": "Workbench, 8 samples"}
    for r in rows:
        peer = peers.get(r["config"])
        ratio = f"{by[peer] / r['median_ms']:.2f}x" if peer else ""
        print(f"| {r['config']} | {r['median_ms']:.0f} | {r['min_ms']:.0f}-{r['max_ms']:.0f} | {ratio} |")
    print("\nOne 8-sample F12, ms per run of each pass (runs):")
    print("| pass | ms per run | runs |")
    print("|---|---|---|")
    for name, ms in profile["per_run_ms"].items():
        print(f"| {name} | {ms:.1f} | {profile['runs'].get(name, 1)} |")
    samples = profile["sample_ms"]
    print(f"a sample: {statistics.median(samples):.1f} ms (median of {len(samples)}); frame total "
          f"{profile['total_ms']:.0f} ms")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_samples.json").write_text(json.dumps({"size": [width, height], "repeats": args.repeats,
                                                        "gpu": gpu.platform.renderer_get(), "rows": rows,
                                                        "profile": profile, "curve": curve}, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
