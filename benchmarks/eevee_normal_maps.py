"""EEVEE's pixels of every Normal Map and Bump case, against ours: the reference images
tests/effects/test_normal_maps.py holds (EEVEE is not run by the tests).

    .venv/bin/python benchmarks/eevee_normal_maps.py [--out DIR] [--cases TEXT]

The cases are tests/helpers/normal_map_cases.py's (a UV sphere, or a cylinder with n-gon caps, under a
tilted sun, a Principled BSDF whose Normal is a Normal Map in tangent, object or world space, or a Bump,
of a generated image). Each is a 64x64 F12 of EEVEE and of ours (16 samples each, read from 32-bit EXR);
the table gives, over the pixels both cover fully, EEVEE's and our mean and spread (std) and the mean
and 99th-percentile absolute difference, and the same without the normal input (how much the normal
map changes the image). Writes DIR/eevee_normal_maps.npz (EEVEE's images, float16) and .json.

--timing ROUNDS: what a normal input costs ours instead: F12 of the sphere without one, with a
tangent-space map and with a bump, at 512x512 and 8 samples, in interleaved rounds (median and spread, ms).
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

from helpers import normal_map_cases as cases  # noqa: E402
from helpers.renders import render_to_exr  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

SAMPLES = 16


def render(name: str, engine: str, folder: Path) -> np.ndarray:
    scene = bpy.data.scenes.new(f"normal maps {name}")
    scene.shaderdemo.light_units = "BLENDER"
    scene.eevee.taa_render_samples = SAMPLES
    scene.shaderdemo.sampling.render_samples = SAMPLES
    cases.build(scene, name)
    scene.render.engine = engine
    try:
        return render_to_exr(scene, folder / f"{engine}.exr")
    finally:
        for ob in list(scene.objects):
            bpy.data.objects.remove(ob)
        bpy.data.scenes.remove(scene)


def compare(ours: np.ndarray, eevee: np.ndarray, plain: np.ndarray) -> dict:
    covered = (ours[..., 3] > 0.999) & (eevee[..., 3] > 0.999)
    a, b, p = ours[..., :3][covered], eevee[..., :3][covered], plain[..., :3][covered]
    difference = np.abs(a - b)
    return {"pixels": int(covered.sum()), "eevee_mean": float(b.mean()), "ours_mean": float(a.mean()),
            "eevee_std": float(b.std()), "ours_std": float(a.std()), "mean_abs": float(difference.mean()),
            "p99_abs": float(np.quantile(difference, 0.99)), "change_by_map": float(np.abs(b - p).mean())}


def timing(rounds: int) -> None:
    """Ours' F12 ms of three cases at 512x512, 8 samples, in interleaved rounds (the first F12 of each,
    which compiles its shaders, not counted)."""
    names = ("no normal input", "tangent", "bump")
    scenes = {}
    for name in names:
        scene = bpy.data.scenes.new(f"timing {name}")
        scene.shaderdemo.light_units = "BLENDER"
        scene.shaderdemo.sampling.render_samples = 8
        cases.build(scene, name)
        scene.render.resolution_x = scene.render.resolution_y = 512
        scene.render.engine = "SHADERDEMO"
        scenes[name] = scene
    times = {name: [] for name in names}
    for round_index in range(rounds + 1):
        for name in names:
            start = time.perf_counter()
            bpy.ops.render.render(scene=scenes[name].name)
            if round_index:
                times[name].append((time.perf_counter() - start) * 1000.0)
    base = np.median(times[names[0]])
    for name in names:
        t = np.array(times[name])
        print(f"{name:18s} median {np.median(t):7.1f} ms  min {t.min():7.1f}  max {t.max():7.1f}  "
              f"x{np.median(t) / base:.3f}")


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", type=Path, default=REPO / "tests" / "data")
    parser.add_argument("--cases", default="")
    parser.add_argument("--timing", type=int, default=0)
    args = parser.parse_args()
    sd.register()
    if args.timing:
        timing(args.timing)
        sd.unregister()
        return
    rows, images = {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        plain = render("no normal input", compat.EEVEE_ENGINE, folder)
        for name, case in cases.CASES.items():
            if args.cases not in name or not cases.available(case):
                continue
            eevee = render(name, compat.EEVEE_ENGINE, folder)
            ours = render(name, "SHADERDEMO", folder)
            images[name] = eevee.astype(np.float16)
            rows[name] = compare(ours, eevee, plain)
    print(f"{'case':24s} {'px':>5s} {'EEVEE':>7s} {'ours':>7s} {'std E':>7s} {'std o':>7s} {'|d|':>7s} "
          f"{'p99':>7s} {'map':>7s}")
    for name, r in rows.items():
        print(f"{name:24s} {r['pixels']:5d} {r['eevee_mean']:7.4f} {r['ours_mean']:7.4f} {r['eevee_std']:7.4f} "
              f"{r['ours_std']:7.4f} {r['mean_abs']:7.4f} {r['p99_abs']:7.4f} {r['change_by_map']:7.4f}")
    args.out.mkdir(parents=True, exist_ok=True)
    if not args.cases:
        np.savez_compressed(args.out / "eevee_normal_maps.npz", **images)
    (args.out / "eevee_normal_maps.json").write_text(json.dumps(
        {"blender": bpy.app.version_string, "samples": SAMPLES, "cases": rows}, indent=1) + "\n")
    sd.unregister()


if __name__ == "__main__":
    main()
