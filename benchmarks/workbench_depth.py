"""Depth precision: our engine next to Workbench on the sweep of tests/depth_cases.py.

    .venv/bin/python benchmarks/workbench_depth.py [--out DIR] [--write-test-data]

For every case (clip start, clip end, distance, gap, draw order, view direction) the share of
pixels showing the front plane, for Workbench (F12, saved as EXR and read back) and for ours
(render_image). Prints the cases where either is below 1 and a summary; writes DIR/workbench_depth.json
and, with --write-test-data, tests/data/workbench_depth.json (Workbench's shares, which
tests/test_depth_precision.py requires us to match or beat).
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
import numpy as np  # noqa: E402

from helpers import depth_cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402


def workbench_share(scene, path: Path) -> float:
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.filepath = str(path)
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    bpy.ops.render.render(write_still=True, scene=scene.name)
    image = bpy.data.images.load(str(path))
    width, height = image.size
    pixels = np.empty(width * height * 4, np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return depth_cases.front_share(pixels.reshape(height, width, 4))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--write-test-data", action="store_true")
    args = parser.parse_args()
    sd.register()
    sd.blender.gpu_context.ensure()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    depth_cases.build(scene)
    results = {}
    with tempfile.TemporaryDirectory() as folder:
        for case in depth_cases.cases():
            depth_cases.set_case(scene, case)
            wb = workbench_share(scene, Path(folder) / "wb.exr")
            scene.render.engine = sd.blender.ENGINE_ID
            ours = depth_cases.front_share(sd.render_image(scene))
            results[depth_cases.key(case)] = {"workbench": wb, "ours": ours}
    print(f"{'case (start|end|distance|gap|order|direction)':58} {'workbench':>9} {'ours':>6}")
    for name, row in results.items():
        if min(row.values()) < 1.0:
            print(f"{name:58} {row['workbench']:9.3f} {row['ours']:6.3f}")
    worse = [n for n, r in results.items() if r["ours"] < r["workbench"]]
    print(f"{len(results)} cases; Workbench right everywhere in {sum(r['workbench'] == 1 for r in results.values())}, "
          f"ours in {sum(r['ours'] == 1 for r in results.values())}; ours worse than Workbench in {len(worse)}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "workbench_depth.json").write_text(json.dumps(results, indent=1))
    if args.write_test_data:
        data = {name: row["workbench"] for name, row in results.items()}
        (REPO / "tests" / "data" / "workbench_depth.json").write_text(json.dumps(data, indent=0, sort_keys=True))
    sd.unregister()


if __name__ == "__main__":
    main()
