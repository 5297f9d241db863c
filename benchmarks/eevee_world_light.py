"""EEVEE against ours on a white diffuse sphere lit only by its World: one of Blender's studio HDRIs
(plain and rotated by a Mapping) and the default Sky Texture (tests/helpers/world_cases.py). Writes
EEVEE's images and the numbers into tests/data/eevee_world_light.npz / .json (what
tests/effects/test_world_light.py compares with: EEVEE is not run by the tests), prints a table, and
the cost of making the World's maps (once per World change) and of a frame with them.

    .venv/bin/python benchmarks/eevee_world_light.py [--samples 16] [--rounds 5]

Ours is measured with L1 (EEVEE's) and L2 harmonics; the errors are over the sphere's pixels (its
edge left out): of the mean colour, and per pixel (luminance) median and 95th percentile. Cycles
(`--cycles N` samples, 0 for none) is the third opinion: the mean errors of ours and of EEVEE against it.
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

from helpers import world_cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.effects import world as world_effect  # noqa: E402
from shaderdemo_addon.render import renderer  # noqa: E402


def eevee_image(scene, folder: Path, engine: str | None = None) -> np.ndarray:
    """(H, W, 4) EEVEE's (or `engine`'s) F12 render through a 32-bit EXR, row 0 at the top."""
    from shaderdemo_addon.core import compat
    scene.render.engine = engine or compat.EEVEE_ENGINE
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    scene.render.filepath = str(folder / "eevee.exr")
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(folder / "eevee.exr"))
    width, height = image.size
    pixels = np.empty(width * height * 4, np.float32)
    image.pixels.foreach_get(pixels)
    bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)[::-1].copy()


def cycles_image(scene, folder: Path, samples: int) -> np.ndarray:
    """Cycles' F12 (CPU, no denoising): the path-traced truth of the same scene."""
    scene.render.engine = "CYCLES"
    scene.cycles.samples, scene.cycles.use_denoising, scene.cycles.device = samples, False, "CPU"
    return eevee_image(scene, folder, engine="CYCLES")


def ours(scene) -> tuple[np.ndarray, dict]:
    scene.render.engine = "SHADERDEMO"
    image = sd.render_image(scene)
    return image, sd.last_frame_stats()


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--samples", type=int, default=16, help="EEVEE's render samples")
    parser.add_argument("--rounds", type=int, default=5, help="rounds of the timing")
    parser.add_argument("--cycles", type=int, default=128, help="Cycles' samples for a third opinion (0: none)")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    mask = world_cases.sphere_mask()
    images, rows = {}, []
    with tempfile.TemporaryDirectory() as folder:
        for case in world_cases.CASES:
            scene = bpy.data.scenes.new(f"world_{case}")
            world_cases.sphere_scene(scene)
            scene.world = world_cases.case_world(case)
            scene.eevee.taa_render_samples = args.samples
            eevee = eevee_image(scene, Path(folder))
            images[case] = eevee[..., :3].astype(np.float32)
            row = {"case": case, "eevee_mean": eevee[..., :3][mask].mean(axis=0).tolist()}
            for bands in (1, 2):
                world_effect.DIFFUSE_BANDS = bands
                renderer.get_renderer().effect_caches["world"].clear()
                start = time.perf_counter()
                image, stats = ours(scene)
                first_ms = (time.perf_counter() - start) * 1000.0
                errors = world_cases.sphere_errors(image, eevee, mask)
                row[f"L{bands}"] = {**errors, "build_ms": stats["world_light"]["build_ms"], "first_frame_ms": first_ms}
            world_effect.DIFFUSE_BANDS = 1
            renderer.get_renderer().effect_caches["world"].clear()
            image = ours(scene)[0]
            if args.cycles:
                cycles = cycles_image(scene, Path(folder), args.cycles)
                row["cycles_mean"] = cycles[..., :3][mask].mean(axis=0).tolist()
                row["ours_vs_cycles"] = world_cases.sphere_errors(image, cycles, mask)["mean_error"]
                row["eevee_vs_cycles"] = world_cases.sphere_errors(eevee, cycles, mask)["mean_error"]
            steady = []
            for _ in range(args.rounds):
                start = time.perf_counter()
                ours(scene)
                steady.append((time.perf_counter() - start) * 1000.0)
            row["frame_ms"] = {"median": float(np.median(steady)), "spread": float(np.ptp(steady))}
            rows.append(row)
        uniform = bpy.data.scenes.new("world_uniform")  # the same sphere under a uniform World: the cost
        world_cases.sphere_scene(uniform)
        uniform.world = world_cases.new_world("WorldUniform")
        timings = {"uniform": [], "hdri": []}
        hdri_scene = bpy.data.scenes["world_hdri"]
        for _ in range(args.rounds):  # interleaved rounds, the same process
            for name, s in (("uniform", uniform), ("hdri", hdri_scene)):
                start = time.perf_counter()
                ours(s)
                timings[name].append((time.perf_counter() - start) * 1000.0)
        uniform_stats = ours(uniform)[1]
    print(f"{'case':14} {'EEVEE mean':>24} {'L1 mean err':>11} {'L1 px med':>9} {'L1 px 95%':>9} "
          f"{'L2 mean err':>11} {'L2 px 95%':>9} {'build ms':>9} {'frame ms':>9} {'ours-Cyc':>8} {'EEVEE-Cyc':>9}")
    for row in rows:
        l1, l2 = row["L1"], row["L2"]
        mean = ", ".join(f"{v:.3f}" for v in row["eevee_mean"])
        print(f"{row['case']:14} {mean:>24} {l1['mean_error']:11.2%} {l1['pixel_median']:9.2%} {l1['pixel_p95']:9.2%} "
              f"{l2['mean_error']:11.2%} {l2['pixel_p95']:9.2%} {l1['build_ms']:9.0f} {row['frame_ms']['median']:9.1f} "
              f"{row.get('ours_vs_cycles', float('nan')):8.2%} {row.get('eevee_vs_cycles', float('nan')):9.2%}")
    cost = {name: {"median": float(np.median(v)), "spread": float(np.ptp(v))} for name, v in timings.items()}
    print(f"frame ms (64 px, interleaved, {args.rounds} rounds): uniform World {cost['uniform']['median']:.1f} "
          f"(spread {cost['uniform']['spread']:.1f}), HDRI World {cost['hdri']['median']:.1f} "
          f"(spread {cost['hdri']['spread']:.1f}); uniform World's world_light stat: {uniform_stats['world_light']}")
    data = REPO / "tests" / "data"
    np.savez_compressed(data / "eevee_world_light.npz", **images)
    result = {"blender": bpy.app.version_string, "eevee_samples": args.samples, "size": world_cases.SIZE,
              "hdri": world_cases.HDRI, "cases": rows, "frame_cost": cost}
    (data / "eevee_world_light.json").write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {data / 'eevee_world_light.npz'} and {data / 'eevee_world_light.json'}")
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
