"""What a spot or point light that does not reach an object costs it: 16 point lights over a field of 16
tiles (a UV sphere on each), each light above its own tile, the surface pass's GPU-synced milliseconds
with every light in every object's list (Light Threshold 0: no light ends) against the lists
(scene/light_reach.py) by the lights' Custom Distance (exact) and by the Light Threshold (0.01), in
interleaved frames of one process; `--before DIR` runs DIR's add-on in alternate processes too.

    .venv/bin/python benchmarks/bench_light_lists.py [--before DIR] [--rounds 3] [--frames 7] [--size 512]

Blender units, 1 sample, no shadows. Prints a table (median and spread of the rounds' medians, the
fastest frame) and the stats' light pairs shaded; writes DIR/bench_light_lists.json.
"""

from __future__ import annotations

import math
import statistics
import sys

import checkouts  # benchmarks/ is the script's folder

VARIANTS = ("every_light", "custom_distance", "threshold")
SPACING = 4.0


def build_scene(bpy, size: int):
    """(scene, the 16 point lights): tiles of 3 m, 4 m apart, a sphere on each, a 2 W light 1.5 m above."""
    import bmesh

    scene = checkouts.camera_scene(bpy, "bench_light_lists", size, (0.0, -14.0, 16.0), (math.radians(40), 0.0, 0.0))
    lights = []
    for index in range(16):
        x, y = SPACING * (index % 4 - 1.5), SPACING * (index // 4 - 1.5)
        for kind in ("tile", "sphere"):
            mesh = bpy.data.meshes.new(f"{kind}{index}")
            bm = bmesh.new()
            if kind == "tile":
                bmesh.ops.create_grid(bm, x_segments=8, y_segments=8, size=1.5)
            else:
                bmesh.ops.create_uvsphere(bm, u_segments=32, v_segments=16, radius=0.5)
            bm.to_mesh(mesh)
            bm.free()
            ob = bpy.data.objects.new(f"{kind}{index}", mesh)
            ob.location = (x, y, 0.5 if kind == "sphere" else 0.0)
            scene.collection.objects.link(ob)
        data = bpy.data.lights.new(f"L{index}", "POINT")
        data.energy, data.use_shadow, data.cutoff_distance = 2.0, False, 2.2
        ob = bpy.data.objects.new(f"L{index}", data)
        ob.location = (x, y, 1.5)
        scene.collection.objects.link(ob)
        lights.append(ob)
    return scene, lights


def set_variant(scene, lights, variant: str) -> None:
    scene.eevee.light_threshold = 0.0 if variant == "every_light" else 0.01
    for ob in lights:
        ob.data.use_custom_distance = variant == "custom_distance"


def run_one(repo: str, frames: int, size: int) -> dict:
    """In this process: each variant's median and fastest lit_objects ms, its frames interleaved."""
    sys.path.insert(0, repo)
    import bpy

    import shaderdemo_addon as sd

    sd.register()
    sd.blender.gpu_context.ensure()
    scene, lights = build_scene(bpy, size)
    samples: dict[str, list] = {variant: [] for variant in VARIANTS}
    pairs = {}
    for frame in range(frames + 1):  # frame 0: the warm-up (compiles, uploads)
        for variant in VARIANTS:
            set_variant(scene, lights, variant)
            sd.render_image(scene)
            stats = sd.last_frame_stats()
            pairs[variant] = stats.get("local_light_pairs", "-")
            if frame:
                samples[variant].append(stats["ms"].get("lit_objects", float("nan")))
    sd.unregister()
    return {variant: {"lit_ms": statistics.median(samples[variant]), "lit_min_ms": min(samples[variant]),
                      "pairs": pairs[variant]} for variant in VARIANTS}


def main(argv: list[str]) -> int:
    args = checkouts.arguments(__doc__, argv)
    if checkouts.print_child_result(run_one, args):
        return 0
    runs = checkouts.collect(__file__, args)
    print("\n| checkout | variant | lit_objects ms: median of rounds | spread (min-max) | fastest | light pairs shaded |")
    print("|---|---|---|---|---|---|")
    table = {}
    for name, results in runs.items():
        for variant in VARIANTS:
            medians = [r[variant]["lit_ms"] for r in results]
            fastest = min(r[variant]["lit_min_ms"] for r in results)
            table[f"{name} {variant}"] = {"lit_ms": statistics.median(medians), "spread": [min(medians), max(medians)],
                                          "lit_min_ms": fastest, "pairs": results[-1][variant]["pairs"]}
            print(f"| {name} | {variant} | {statistics.median(medians):.1f} | {min(medians):.1f}-{max(medians):.1f} "
                  f"| {fastest:.1f} | {results[-1][variant]['pairs']} |")
    checkouts.write_json(args, "bench_light_lists.json", {"runs": runs, "table": table})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
