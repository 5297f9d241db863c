"""What glass shows of what is behind it, EEVEE's (its defaults; the scene's Ray Tracing on; and the
glass material's Raytraced Transmission on too), Cycles' and ours: tests/helpers/glass_cases.py's clear pane before a red emissive wall under a grey World.

    .venv/bin/python benchmarks/eevee_glass.py [--out DIR] [--write-test-data]

F12 through bpy.ops.render.render, 32-bit EXR, the Standard view transform; EEVEE at 16 samples, Cycles at
64 (no denoising). --write-test-data writes the peers' numbers to tests/data/eevee_glass.json
(tests/effects/test_glass.py holds ours to them). Prints a table, writes DIR/eevee_glass.json.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402

from helpers import glass_cases as cases  # noqa: E402
from helpers.renders import render_to_exr  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

RENDERERS = {  # name -> (engine, the scene's EEVEE Ray Tracing, the glass material's Raytraced Transmission)
    "EEVEE": (compat.EEVEE_ENGINE, False, False),
    "EEVEE, Ray Tracing on": (compat.EEVEE_ENGINE, True, False),
    "EEVEE, Ray Tracing and the glass's Raytraced Transmission on": (compat.EEVEE_ENGINE, True, True),
    "Cycles": ("CYCLES", False, False),
    "ours": ("SHADERDEMO", False, False),
}


def measure(name: str, folder: Path) -> dict:
    engine, raytracing, raytraced_transmission = RENDERERS[name]
    scene = bpy.data.scenes.new(name)
    cases.build(scene)
    scene.render.engine = engine
    scene.eevee.taa_render_samples = 16
    scene.eevee.use_raytracing = raytracing
    bpy.data.materials["Glass"].use_raytrace_refraction = raytraced_transmission
    scene.cycles.samples, scene.cycles.use_denoising = 64, False
    through, wall = cases.through_pane(render_to_exr(scene, folder / "glass.exr"))
    return {"through_pane": through, "wall": wall}


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--write-test-data", action="store_true")
    args = parser.parse_args(argv)
    sd.register()
    folder = Path(tempfile.mkdtemp())
    result = {name: measure(name, folder) for name in RENDERERS}
    print("| renderer | through the pane (rgb) | the wall beside it |")
    print("|---|---|---|")
    for name, row in result.items():
        print(f"| {name} | {', '.join(f'{v:.3f}' for v in row['through_pane'])} | "
              f"{', '.join(f'{v:.3f}' for v in row['wall'])} |")
    if args.write_test_data:
        peers = {name: row for name, row in result.items() if name != "ours"}
        (REPO / "tests" / "data" / cases.DATA).write_text(json.dumps(
            {"blender": bpy.app.version_string, "size": cases.SIZE, "renderers": peers}, indent=1))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eevee_glass.json").write_text(json.dumps(result, indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
