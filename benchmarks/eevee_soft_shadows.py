"""Soft shadows from a light's size, EEVEE's and ours: the penumbra's 10-90 % width across a straight
edge (tests/helpers/soft_shadow_cases.py) over a sweep of sun angles, spot radii and distances, with the
width a disc light's geometry gives and Cycles' (the path-traced reference, where EEVEE's sun penumbrae are
narrower than the geometry); the floor's light under a card whose material has alpha
(tests/helpers/alpha_shadow_cases.py: an alpha checker, a constant alpha Dithered and Blended, Transparent
Shadows off); and what soft and alpha shadows cost.

    .venv/bin/python benchmarks/eevee_soft_shadows.py [--out DIR] [--write-test-data] [--eevee edges,alpha,cycles]

F12 through bpy.ops.render.render, 32-bit EXR, EEVEE at EEVEE_SAMPLES render samples (its shadows traced
through its maps, jittered over the samples; defaults otherwise). --write-test-data writes EEVEE's
profiles, widths and card values and Cycles' widths (CYCLES_SAMPLES, direct light only, no denoising) to
tests/data/eevee_soft_shadows.json (tests/effects/test_soft_shadows.py and test_alpha_shadows.py hold ours
to them); --eevee names the parts EEVEE (or Cycles: "cycles") renders again ("": none), the others read
from there. Timing, at 960x540, interleaved rounds, medians of 5: F12
of a case with its light soft against the same light of size 0 (the soft lookup not compiled in), and
the depth pass of its map (what a light spread over the samples would draw once per sample instead of
once). Prints a table, writes DIR/eevee_soft_shadows.json.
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
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402

from helpers import alpha_shadow_cases, soft_shadow_cases as cases  # noqa: E402
from helpers.renders import render_to_exr  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

EEVEE_SAMPLES = 32
CYCLES_SAMPLES = 512
TIMING_SIZE = (960, 540)


def case_scene(case, engine: str):
    scene = bpy.data.scenes.new(cases.case_name(case))
    scene.render.engine = engine
    scene.eevee.taa_render_samples = EEVEE_SAMPLES
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.max_bounces = CYCLES_SAMPLES, False, 0
    return scene, cases.build(scene, case)


def measure(engine: str, folder: Path) -> dict:
    out = {}
    for case in cases.CASES:
        scene, occluder = case_scene(case, engine)
        visibility = cases.profile(lambda s: render_to_exr(s, folder / "f12.exr"), scene, occluder)
        out[cases.case_name(case)] = {"width": cases.penumbra_width(visibility), "edge_mean": cases.edge_mean(visibility),
                                      "profile": [round(float(v), 5) for v in visibility]}
    return out


def measure_alpha(engine: str, folder: Path) -> dict:
    out = {}
    for name in alpha_shadow_cases.CASES:
        scene = bpy.data.scenes.new(f"alpha {name}")
        scene.render.engine = engine
        scene.eevee.taa_render_samples = EEVEE_SAMPLES
        card = alpha_shadow_cases.build(scene, name)
        out[name] = alpha_shadow_cases.visibility(lambda s: render_to_exr(s, folder / "f12.exr"), scene, card)
    return out


def timing(folder: Path) -> dict:
    """F12 ms of the spot r 0.5 m case soft and hard, interleaved, and its map's depth pass."""
    case = ("SPOT", 0.5, 1.0, 4.0)
    scene, _ = case_scene(case, "SHADERDEMO")
    scene.render.resolution_x, scene.render.resolution_y = TIMING_SIZE
    light = next(ob.data for ob in scene.objects if ob.type == "LIGHT")
    times = {"soft": [], "hard": []}
    for _ in range(5):
        for key, size in (("soft", 0.5), ("hard", 0.0)):
            light.shadow_soft_size = size
            render_to_exr(scene, folder / "t.exr")  # compiles the variant, draws the map
            start = time.perf_counter()
            render_to_exr(scene, folder / "t.exr")
            times[key].append((time.perf_counter() - start) * 1000.0)
    depth = []
    for _ in range(3):
        sd.render.renderer.get_renderer().forget_scene_data()
        render_to_exr(scene, folder / "t.exr")
        depth.append(sum(v for k, v in sd.last_frame_stats()["ms"].items() if k.startswith("shadow_depth")))
    stats = sd.last_frame_stats()
    return {"f12_ms": {k: statistics.median(v) for k, v in times.items()},
            "f12_ms_spread": {k: [min(v), max(v)] for k, v in times.items()},
            "depth_pass_ms": statistics.median(depth), "samples": stats.get("samples"),
            "surfaces_ms": {k: v for k, v in stats["ms"].items() if k.startswith("surfaces")}}


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--write-test-data", action="store_true")
    parser.add_argument("--eevee", default="edges,alpha", help="the parts EEVEE renders again")
    args = parser.parse_args(argv)
    sd.register()
    folder = Path(tempfile.mkdtemp())
    data_path = REPO / "tests" / "data" / cases.DATA
    stored = json.loads(data_path.read_text()) if data_path.exists() else {}
    parts = set(filter(None, args.eevee.split(",")))
    eevee = measure(compat.EEVEE_ENGINE, folder) if "edges" in parts else stored["cases"]
    eevee_alpha = measure_alpha(compat.EEVEE_ENGINE, folder) if "alpha" in parts else stored["alpha"]
    cycles = {name: {"width": row["width"]} for name, row in measure("CYCLES", folder).items()} \
        if "cycles" in parts else stored["cycles"]
    if args.write_test_data:
        data_path.write_text(json.dumps({"eevee_samples": EEVEE_SAMPLES, "cycles_samples": CYCLES_SAMPLES,
                                         "size": cases.SIZE, "view": cases.VIEW, "cases": eevee,
                                         "cycles": cycles, "alpha": eevee_alpha}, indent=1))
    ours = measure("SHADERDEMO", folder)
    ours_alpha = measure_alpha("SHADERDEMO", folder)
    result = {"cases": {}, "alpha": {name: {"eevee": eevee_alpha[name], "ours": ours_alpha[name]}
                                      for name in alpha_shadow_cases.CASES}, "timing": timing(folder)}
    print("| case | geometric width | Cycles | EEVEE | ours | ours / Cycles | ours / EEVEE | EEVEE edge mean | ours |")
    print("|---|---|---|---|---|---|---|---|---|")
    for case in cases.CASES:
        name = cases.case_name(case)
        e, o = eevee[name], ours[name]
        row = {"geometric": cases.geometric_width(case), "cycles": cycles[name]["width"], "eevee": e["width"],
               "ours": o["width"], "ratio_cycles": o["width"] / max(cycles[name]["width"], 1e-9),
               "ratio": o["width"] / max(e["width"], 1e-9), "eevee_edge_mean": e["edge_mean"],
               "ours_edge_mean": o["edge_mean"]}
        result["cases"][name] = row
        print(f"| {name} | {row['geometric'] * 100:.1f} cm | {row['cycles'] * 100:.1f} cm | {row['eevee'] * 100:.1f} cm "
              f"| {row['ours'] * 100:.1f} cm | {row['ratio_cycles']:.2f} | {row['ratio']:.2f} | {row['eevee_edge_mean']:.3f} "
              f"| {row['ours_edge_mean']:.3f} |")
    print("| card | EEVEE floor visibility | ours |")
    print("|---|---|---|")
    for name, row in result["alpha"].items():
        print(f"| {name} | {row['eevee']:.3f} | {row['ours']:.3f} |")
    t = result["timing"]
    print(f"F12 at {TIMING_SIZE[0]}x{TIMING_SIZE[1]}, spot r 0.5 m: soft {t['f12_ms']['soft']:.0f} ms "
          f"({t['f12_ms_spread']['soft'][0]:.0f}-{t['f12_ms_spread']['soft'][1]:.0f}), hard {t['f12_ms']['hard']:.0f} ms "
          f"({t['f12_ms_spread']['hard'][0]:.0f}-{t['f12_ms_spread']['hard'][1]:.0f}); its map's depth pass "
          f"{t['depth_pass_ms']:.1f} ms (x the samples for a light spread over them)")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eevee_soft_shadows.json").write_text(json.dumps(result, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
