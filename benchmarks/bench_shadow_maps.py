"""What soft shadows, alpha shadows and each extra shadow map cost an F12, and the limits the number of
shadowed lights meets.

    .venv/bin/python benchmarks/bench_shadow_maps.py [--size 960x540] [--repeats 5] [--out DIR]

Rows, each F12 (bpy.ops.render.render, write_still off, wall clock, 8 samples) after one warm-up, run
interleaved round by round (the machine's load shifts hit all alike), median and spread (min-max):
- soft against hard: tests/helpers/soft_shadow_cases.py's spot of radius 0.5 m over an edge, and the same
  spot of radius 0 (the soft lookup not compiled in), for each shadow Filter (the map re-used, as while
  nothing moves: the cost is the lookup), with the surfaces' pass time (stats["ms"]);
- alpha: tests/helpers/alpha_shadow_cases.py's card, an alpha checker (the caster shader with UVs and the
  image, the map drawn once) and a constant alpha of 0.5 Dithered (the map drawn again each sample),
  against the same card with Transparent Shadows off (the depth-only caster), with each depth pass's ms;
- maps: tests/effects/test_shadow_count.py's row of 1, 2, 4 and 8 shadowed spots (each its box), the F12
  with the maps re-used and the depth passes' ms when they are drawn, and each map's memory.
The limits: the fragment stage's texture units and uniform components (gpu.capabilities), the FrameData
uniform block's size, the largest texture. Prints tables, writes DIR/bench_shadow_maps.json.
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
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402
import gpu  # noqa: E402

from effects.test_shadow_count import _row  # noqa: E402
from helpers import alpha_shadow_cases, soft_shadow_cases  # noqa: E402
from helpers.scenes import in_blender_units, ortho_camera  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.draw import frame_data  # noqa: E402
from shaderdemo_addon.effects.shadows import FILTER_CODES  # noqa: E402

SAMPLES = 8


def f12_ms(scene) -> float:
    start = time.perf_counter()
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render()
    return (time.perf_counter() - start) * 1000.0


def new_scene(name):
    scene = in_blender_units(bpy.data.scenes.new(name))
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.sampling.render_samples = SAMPLES
    return scene


def sized(scene, size):
    scene.render.resolution_x, scene.render.resolution_y = size
    return scene


def rows(size) -> dict:
    """row name -> (scene, what to set before its F12)."""
    out = {}
    for name in FILTER_CODES:
        for soft in (True, False):
            scene = new_scene(f"edge {name} {soft}")
            soft_shadow_cases.build(scene, ("SPOT", 0.5 if soft else 0.0, 1.0, 4.0))
            scene.shaderdemo.shadows.filter = name
            out[f"spot r {'0.5' if soft else '0'}, {name}"] = sized(scene, size)
    for name in ("checker", "half dithered", "checker, transparent shadows off"):
        scene = new_scene(f"card {name}")
        alpha_shadow_cases.build(scene, name)
        out[f"card: {name}"] = sized(scene, size)
    for count in (1, 2, 4, 8):
        scene = new_scene(f"row {count}")
        _row(scene, count)
        ortho_camera(scene, scale=8.0)
        out[f"{count} shadowed spots"] = sized(scene, size)
    return out


def depth_ms(scene) -> float:
    """The depth passes' ms of one F12 that draws every map (summed over the samples that draw one)."""
    sd.render.renderer.get_renderer().forget_scene_data()
    f12_ms(scene)
    stats = sd.last_frame_stats()
    return sum(v for k, v in stats["ms"].items() if k.startswith("shadow_depth"))


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", default="960x540")
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    args = parser.parse_args(argv)
    size = tuple(int(v) for v in args.size.split("x"))
    sd.register()
    scenes = rows(size)
    times = {name: [] for name in scenes}
    lit = {name: [] for name in scenes}
    for scene in scenes.values():
        f12_ms(scene)  # warm-up: compiles, draws the maps
    for _ in range(args.repeats):
        for name, scene in scenes.items():
            times[name].append(f12_ms(scene))
            stats = sd.last_frame_stats()
            lit[name].append(sum(v for k, v in stats["ms"].items() if k.startswith("lit_objects")))
    result = {"size": size, "samples": SAMPLES, "rows": {}}
    for name, scene in scenes.items():
        f12_ms(scene)
        maps = sd.last_frame_stats()["shadow_maps"]
        result["rows"][name] = {
            "f12_ms": statistics.median(times[name]), "spread": [min(times[name]), max(times[name])],
            "surfaces_ms": statistics.median(lit[name]), "depth_ms": depth_ms(scene),
            "maps": len(maps), "soft": [m["soft"] for m in maps],
            "map_mib": [m["size"][0] * m["size"][1] * 4 / 2**20 for m in maps]}
    caps = gpu.capabilities
    result["limits"] = {"fragment_texture_units": caps.max_textures_frag_get(),
                        "fragment_uniform_components": caps.max_uniforms_frag_get(),
                        "max_texture_size": caps.max_texture_size_get(),
                        "frame_data_bytes": frame_data.FRAME_DATA_FLOATS * 4,
                        "max_shadows": frame_data.MAX_SHADOWS}
    print(f"F12 at {size[0]}x{size[1]}, {SAMPLES} samples, medians of {args.repeats} interleaved rounds")
    print("| row | F12 ms (spread) | surfaces ms | depth passes ms (drawn) | maps | MiB a map |")
    print("|---|---|---|---|---|---|")
    for name, row in result["rows"].items():
        print(f"| {name} | {row['f12_ms']:.0f} ({row['spread'][0]:.0f}-{row['spread'][1]:.0f}) | "
              f"{row['surfaces_ms']:.1f} | {row['depth_ms']:.1f} | {row['maps']} | "
              f"{', '.join(f'{m:.0f}' for m in sorted(set(row['map_mib'])))} |")
    print("limits:", result["limits"])
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_shadow_maps.json").write_text(json.dumps(result, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
