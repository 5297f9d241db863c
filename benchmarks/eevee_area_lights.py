"""EEVEE's area lights against ours in the Blender units: the numbers tests/scene/test_area_lights.py holds
(EEVEE is not run by the tests), and the cost of an area light.

    .venv/bin/python benchmarks/eevee_area_lights.py [--out DIR] [--cases TEXT] [--ours-only] [--no-timing] [--cycles]

tests/helpers/area_light_cases.py's cases: (1) the diffuse floor, one area light over the white plane
(shape x size x distance x tilt, spread, size 0, 100 m, an ellipse with an axis 0, a light partly below
the horizon, one facing away): EEVEE's 8x8 render (1 sample, light threshold 1e-6) of a 1 cm view of the
origin, its mean; (2) the highlight, a Principled sphere (metallic 0 / 1 x roughness 0.1-1) under a 1 m
square or disk: the means over the sphere's inner disc and its quadrant facing the light, 64x64, EEVEE
at 16 samples, and our float64 reference (principled_reference); (3) the shadow, a box between a 1 m
area light and the floor (64x64, 16 samples): the floor's value at the centre, the shadow region (the
floor keeping under half its light, point_shadow_cases.shadow_region) and its intersection over union
with ours. Every render is an F12 (bpy.ops.render.render) read from 32-bit EXR. (4) Cost: ours at 960x540,
a floor and a sphere under one spot light and 0, 1 (a square), 2 (and a disk) or 4 area lights, interleaved
rounds, medians of the F12 and of the surface pass.
Prints tables; writes DIR/eevee_area_lights.json (default tests/data/; --cases keeps the other rows;
--ours-only measures ours again beside the stored EEVEE numbers; --cycles adds Cycles' floor values, a
third opinion where EEVEE and ours differ).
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

from eevee_light_units import engine_value, linear_render  # noqa: E402  (benchmarks/ is the script's folder)
from helpers import area_light_cases as cases  # noqa: E402
from helpers import light_unit_cases as unit_cases  # noqa: E402
from helpers import point_shadow_cases, principled_cases  # noqa: E402
from helpers.scenes import black_world, link, ortho_camera, remove_light  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

TIMING_SIZE = (960, 540)


def new_scene(name: str, samples: int = 1):
    scene = bpy.data.scenes.new(name)
    scene.eevee.taa_render_samples = samples
    scene.eevee.light_threshold = 1e-6
    scene.shaderdemo.light_units = "BLENDER"
    return scene


def floor_rows(folder: Path, only, stored, cycles: bool = False) -> list[dict]:
    scene = new_scene("area_floor")
    unit_cases.plane_scene(scene)
    if cycles:
        scene.render.engine = "CYCLES"  # its settings exist once it is the engine
        scene.cycles.samples = 256
    rows = []
    for case in cases.floor_cases():
        if only and only not in case["label"] or (stored is not None and case["label"] not in stored):
            continue
        light = cases.add_area_light(scene, case)
        eevee = stored[case["label"]]["eevee"] if stored is not None else engine_value(scene, compat.EEVEE_ENGINE, folder)[0]
        ours = float(engine_value(scene, "SHADERDEMO", folder)[0])
        row = dict(label=case["label"], case=case, eevee=float(eevee), ours=ours)
        if cycles or (stored is not None and "cycles" in stored[case["label"]]):
            row["cycles"] = float(engine_value(scene, "CYCLES", folder)[0]) if cycles else stored[case["label"]]["cycles"]
        remove_light(light)
        rows.append(row)
        print(f"| {case['label']} | {eevee:.5g} | {ours:.5g} | {_percent(ours, eevee)} | "
              f"{row.get('cycles', float('nan')):.5g} |", flush=True)
    return rows


def highlight_rows(folder: Path, only, stored) -> list[dict]:
    scene = new_scene("area_highlight", 16)
    sphere = principled_cases.build(scene)
    rows = []
    for case in cases.highlight_cases():
        if only and only not in case["label"] or (stored is not None and case["label"] not in stored):
            continue
        light = cases.set_highlight_case(scene, sphere, case)
        size = principled_cases.SIZE
        eevee = stored[case["label"]]["eevee"] if stored is not None else principled_cases.means(
            linear_render(scene, compat.EEVEE_ENGINE, size, size, folder))
        ours = principled_cases.means(linear_render(scene, "SHADERDEMO", size, size, folder))
        reference = principled_cases.means(principled_cases.reference(scene))
        remove_light(light)
        rows.append(dict(label=case["label"], case=case, eevee=eevee, ours=ours, reference=reference))
        print(f"| {case['label']} | {eevee[0][0]:.4f} / {eevee[1][0]:.4f} | {ours[0][0]:.4f} / {ours[1][0]:.4f} "
              f"| {reference[0][0]:.4f} / {reference[1][0]:.4f} |", flush=True)
    return rows


def shadow_result(folder: Path, stored) -> dict:
    scene = new_scene("area_shadow", 16)
    black_world(scene, "AreaShadowBlack")
    box, _light = cases.shadow_scene(scene)
    size = cases.SHADOW_SIZE
    result = {}
    for label, engine in (("eevee", compat.EEVEE_ENGINE), ("ours", "SHADERDEMO")):
        if label == "eevee" and stored is not None:
            result[label] = stored[label]
            continue
        render = lambda s: linear_render(s, engine, size, size, folder)  # noqa: E731
        with_shadow, without_shadow = point_shadow_cases.render_both(scene, box, render)
        region = point_shadow_cases.shadow_region(with_shadow, without_shadow)
        result[label] = dict(centre=cases.shadow_centre(with_shadow),
                             centre_unshadowed=cases.shadow_centre(without_shadow), pixels=int(region.sum()),
                             region=cases.packed_region(region),
                             floor_mean=float(with_shadow[..., :3].mean()))
    regions = [cases.stored_region(result[k]["region"]) for k in ("eevee", "ours")]
    result["iou"] = float((regions[0] & regions[1]).sum() / max((regions[0] | regions[1]).sum(), 1))
    return result


def timing(folder: Path, rounds: int = 5) -> dict:
    """ms of an F12 and of its surface pass at TIMING_SIZE under one spot light and area lights (interleaved
    rounds)."""
    scene = new_scene("area_timing")
    scene.render.resolution_x, scene.render.resolution_y = TIMING_SIZE
    scene.render.resolution_percentage = 100
    principled_cases.build(scene)
    point_shadow_cases.add_floor(scene, 20.0, -1.0)
    ortho_camera(scene, scale=8.0, location=(0.0, -6.0, 6.0), rotation=(0.785, 0.0, 0.0))
    spot = bpy.data.lights.new("TimingSpot", "SPOT")
    spot.energy, spot.use_shadow = 500.0, False
    link(scene, spot.name, spot).location = (0.0, 0.0, 5.0)
    lights = []
    for k in range(4):
        case = dict(shape=("SQUARE", "DISK", "RECTANGLE", "ELLIPSE")[k], size=1.0, size_y=0.5, height=3.0,
                    tilt=30.0 * k - 45.0, spread=180.0, facing=True, shift=0.0, specular_factor=1.0)
        lights.append(cases.add_area_light(scene, case, f"TimingArea{k}"))
    configs = {"spot": 0, "spot + square": 1, "spot + square, disk": 2, "spot + 4 area lights": 4}
    times = {name: [] for name in configs}
    surface = {name: [] for name in configs}
    for _ in range(rounds):
        for name, count in configs.items():
            for k, ob in enumerate(lights):
                ob.hide_render = k >= count
            linear_render(scene, "SHADERDEMO", *TIMING_SIZE, folder)  # the variant compiled
            start = time.perf_counter()
            linear_render(scene, "SHADERDEMO", *TIMING_SIZE, folder)
            times[name].append((time.perf_counter() - start) * 1000.0)
            surface[name].append(sd.last_frame_stats()["ms"]["lit_objects"])  # the surface pass alone
    return dict(size=list(TIMING_SIZE), rounds=rounds, f12_ms={k: statistics.median(v) for k, v in times.items()},
                f12_spread_ms={k: [min(v), max(v)] for k, v in times.items()},
                surface_ms={k: statistics.median(v) for k, v in surface.items()},
                surface_spread_ms={k: [min(v), max(v)] for k, v in surface.items()})


def _percent(ours: float, eevee: float) -> str:
    return f"{100.0 * (ours / eevee - 1.0):+.2f} %" if abs(eevee) > 1e-6 else f"{ours:.2g} vs 0"


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "tests" / "data"))
    parser.add_argument("--cases", help="only the cases whose label contains this text")
    parser.add_argument("--ours-only", action="store_true", help="EEVEE not run: its stored numbers kept")
    parser.add_argument("--no-timing", action="store_true")
    parser.add_argument("--cycles", action="store_true", help="the floor cases with Cycles (256 samples) too")
    args = parser.parse_args(argv)
    sd.register()
    path = Path(args.out) / "eevee_area_lights.json"
    old = json.loads(path.read_text()) if path.exists() else {}
    stored = (lambda key: {r["label"]: r for r in old.get(key, [])} if args.ours_only else None)
    folder = Path(tempfile.mkdtemp())
    print("| floor case | EEVEE | ours | ours / EEVEE | Cycles |\n|---|---|---|---|---|")
    floor = floor_rows(folder, args.cases, stored("floor"), args.cycles)
    print("| highlight case (disc / facing quadrant, red) | EEVEE | ours | reference |\n|---|---|---|---|")
    highlight = highlight_rows(folder, args.cases, stored("highlight"))
    shadow = shadow_result(folder, old.get("shadow") if args.ours_only else None) if not args.cases else old.get("shadow")
    if shadow:
        print(f"shadow: centre EEVEE {shadow['eevee']['centre']:.4f} ours {shadow['ours']['centre']:.4f} "
              f"(unshadowed {shadow['eevee']['centre_unshadowed']:.4f} / {shadow['ours']['centre_unshadowed']:.4f}); "
              f"region {shadow['eevee']['pixels']} / {shadow['ours']['pixels']} px, IoU {shadow['iou']:.3f}")
    cost = old.get("timing")
    if not args.no_timing and not args.cases:
        cost = timing(folder)
        print(f"{cost['size'][0]}x{cost['size'][1]}, ms, median of {cost['rounds']} [min, max]:")
        print("| lights | F12 | surface pass |\n|---|---|---|")
        for k in cost["f12_ms"]:
            print(f"| {k} | {cost['f12_ms'][k]:.0f} {[round(x) for x in cost['f12_spread_ms'][k]]} "
                  f"| {cost['surface_ms'][k]:.0f} {[round(x) for x in cost['surface_spread_ms'][k]]} |")
    if args.cases:  # a part of the sweep again: the other rows stay
        for key, rows in (("floor", floor), ("highlight", highlight)):
            measured = {r["label"] for r in rows}
            rows[:0] = [r for r in old.get(key, []) if r["label"] not in measured]
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"blender": bpy.app.version_string, "gpu": __import__("gpu").platform.renderer_get(),
                                "floor": floor, "highlight": highlight, "shadow": shadow, "timing": cost}, indent=1))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
