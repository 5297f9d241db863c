"""EEVEE's Principled BSDF against ours in the Blender units: a sphere (tests/helpers/principled_cases.py)
swept over roughness x metallic x light kind (sun, spot, point, a uniform World alone), the mean colour
over its inner disc and over the quadrant facing the light; the numbers tests/effects/test_principled.py
holds (EEVEE is not run by the tests).

    .venv/bin/python benchmarks/eevee_principled.py [--out DIR] [--cases TEXT] [--samples N] [--ours-only]

Each case is a 64x64 F12 render of EEVEE (16 samples: its soft shadows and jitter settle; light
threshold 1e-6) and of ours, read from 32-bit EXR, and our float64 reference (principled_reference).
Prints a table (ours / EEVEE per case) and writes DIR/eevee_principled.json (default: tests/data/; with
--cases, the other rows already there are kept; --ours-only measures ours and the reference again beside
the EEVEE numbers already there, after a change of ours, without EEVEE's 25 minutes). Also glass (Transmission Weight 1) under the World and a sun.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

from eevee_light_units import linear_render  # noqa: E402  (benchmarks/ is the script's folder)
from helpers import principled_cases as cases  # noqa: E402
from helpers.scenes import remove_light  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "tests" / "data"))
    parser.add_argument("--cases", help="only the cases whose label contains this text")
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--ours-only", action="store_true",
                        help="measure ours and the reference again beside the stored EEVEE numbers (EEVEE not run)")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    scene = bpy.data.scenes.new("eevee_principled")
    scene.eevee.taa_render_samples = args.samples
    scene.eevee.light_threshold = 1e-6
    sphere = cases.build(scene)
    path = Path(args.out) / "eevee_principled.json"
    stored = {r["label"]: r for r in json.loads(path.read_text())["rows"]} if args.ours_only else {}
    rows = []
    with tempfile.TemporaryDirectory() as temp:
        for case in cases.cases():
            if (args.cases and args.cases not in case["label"]) or (args.ours_only and case["label"] not in stored):
                continue
            light = cases.set_case(scene, sphere, case)
            start = time.perf_counter()
            if args.ours_only:
                eevee_means, eevee_ms = stored[case["label"]]["eevee"], stored[case["label"]]["eevee_ms"]
            else:
                eevee_means = cases.means(linear_render(scene, compat.EEVEE_ENGINE, cases.SIZE, cases.SIZE, Path(temp)))
                eevee_ms = (time.perf_counter() - start) * 1000.0
            ours = linear_render(scene, "SHADERDEMO", cases.SIZE, cases.SIZE, Path(temp))
            reference = cases.reference(scene)
            rows.append({"label": case["label"], "case": case, "eevee": eevee_means, "ours": cases.means(ours),
                         "reference": cases.means(reference), "eevee_ms": eevee_ms})
            if light is not None:
                remove_light(light)
            print_row(rows[-1])
    path.parent.mkdir(parents=True, exist_ok=True)
    if (args.cases or args.ours_only) and path.exists():  # a part of the sweep again: the other rows stay
        measured = {r["label"] for r in rows}
        rows = [r for r in json.loads(path.read_text())["rows"] if r["label"] not in measured] + rows
    path.write_text(json.dumps({
        "blender": bpy.app.version_string, "gpu": __import__("gpu").platform.renderer_get(),
        "eevee_samples": args.samples, "rows": rows}, indent=1))
    sd.unregister()
    return 0


def print_row(r: dict) -> None:
    eevee, ours, ref = (np.array(r[k]) for k in ("eevee", "ours", "reference"))
    ratio = ours.mean(axis=1) / np.maximum(eevee.mean(axis=1), 1e-9)
    if not print_row.header:
        print("| case | EEVEE disc (rgb) | ours disc (rgb) | ours / EEVEE: disc, lit quadrant | ours vs reference |")
        print("|---|---|---|---|---|")
        print_row.header = True
    print(f"| {r['label']} | ({', '.join(f'{v:.4f}' for v in eevee[0])}) | ({', '.join(f'{v:.4f}' for v in ours[0])}) | "
          f"{ratio[0]:.3f}, {ratio[1]:.3f} | {np.abs(ours - ref).max():.1e} |", flush=True)


print_row.header = False


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
