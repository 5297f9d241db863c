"""EEVEE's Principled inputs from images against ours: the Principled sphere (tests/helpers/
principled_map_cases.py) under a sun and a dim World, its Metallic / Roughness / Specular IOR Level from an
8-bit Non-Color image as users and the glTF importer link them (an ORM image through Separate Color, a
roughness map through a ColorRamp, a metallic mask, a specular map through Invert and Map Range, an opacity
map through a Map Range into Alpha); per case
the mean |ours - EEVEE| over the sphere's inner disc and the mean |EEVEE with the map - EEVEE with the
socket's constant| (the difference the map makes: what ours drew before it read the map).

    .venv/bin/python benchmarks/eevee_principled_textures.py [--out DIR] [--samples N] [--cases TEXT]

64x64 F12 renders through 32-bit EXR (EEVEE 16 samples, ours its default). Prints a table; writes
DIR/eevee_principled_textures.json (the numbers) and .npz (EEVEE's images, which
tests/effects/test_principled_maps.py compares ours with; EEVEE is not run by the tests).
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
from helpers import principled_cases as spheres  # noqa: E402
from helpers import principled_map_cases as cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402


def disc_error(a: np.ndarray, b: np.ndarray) -> float:
    inner, _, _ = spheres.discs()
    return float(np.abs(np.asarray(a)[..., :3] - np.asarray(b)[..., :3])[inner].mean())


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "tests" / "data"))
    parser.add_argument("--samples", type=int, default=16)
    parser.add_argument("--cases", help="only the cases whose name contains this text (the others stored are kept)")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    scene = bpy.data.scenes.new("eevee_principled_textures")
    scene.eevee.taa_render_samples = args.samples
    scene.eevee.light_threshold = 1e-6
    sphere = cases.build_sphere(scene)
    rows, images = [], {}
    print("| case | mean abs ours - EEVEE | mean abs EEVEE map - constant | ours before (constant) - EEVEE | "
          "constant: ours - EEVEE | EEVEE s |")
    print("|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as temp:
        for name in (n for n in cases.CASES if not args.cases or args.cases in n):
            renders = {}
            for maps in (name, None):
                cases.set_maps(sphere, maps)
                cases.set_base(sphere, name)
                start = time.perf_counter()
                renders["eevee", maps] = linear_render(scene, compat.EEVEE_ENGINE, spheres.SIZE, spheres.SIZE, Path(temp))
                eevee_s = time.perf_counter() - start
                renders["ours", maps] = linear_render(scene, "SHADERDEMO", spheres.SIZE, spheres.SIZE, Path(temp))
            images[name] = renders["eevee", name][..., :3].astype(np.float32)
            row = {"case": name, "ours_vs_eevee": disc_error(renders["ours", name], renders["eevee", name]),
                   "map_difference": disc_error(renders["eevee", name], renders["eevee", None]),
                   "before_vs_eevee": disc_error(renders["ours", None], renders["eevee", name]),
                   "constant_ours_vs_eevee": disc_error(renders["ours", None], renders["eevee", None]),
                   "eevee_means": spheres.means(renders["eevee", name])[0],
                   "ours_means": spheres.means(renders["ours", name])[0], "eevee_s": eevee_s}
            rows.append(row)
            print(f"| {name} | {row['ours_vs_eevee']:.4f} | {row['map_difference']:.4f} | "
                  f"{row['before_vs_eevee']:.4f} | {row['constant_ours_vs_eevee']:.4f} | {eevee_s:.1f} |", flush=True)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.cases and (out / "eevee_principled_textures.json").exists():  # the other cases stay
        measured = {r["case"] for r in rows}
        kept = [r for r in json.loads((out / "eevee_principled_textures.json").read_text())["rows"]
                if r["case"] not in measured]
        rows = kept + rows
        stored = np.load(out / "eevee_principled_textures.npz")
        images = {**{k: stored[k] for k in stored.files if k not in images}, **images}
    np.savez_compressed(out / "eevee_principled_textures.npz", **images)
    (out / "eevee_principled_textures.json").write_text(json.dumps({
        "blender": bpy.app.version_string, "gpu": __import__("gpu").platform.renderer_get(),
        "eevee_samples": args.samples, "rows": rows}, indent=1))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
