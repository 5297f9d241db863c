"""EEVEE's point-light shadows, the reference tests/effects/test_point_shadows.py holds (EEVEE is not run by
the tests), and ours beside them.

    .venv/bin/python benchmarks/eevee_point_shadows.py [--out DIR] [--write-test-data]

Blender's startup scene with a 20 m floor at z = -1 (tests/helpers/point_shadow_cases.py): the region of
the floor in the cube's shadow from the startup point light, EEVEE's and ours, and their intersection
over union; the floor's mean in the lower half of the frame. A 1000 W point light 3 m over a floor with
a box between them: the floor's value under the box. F12 through bpy.ops.render.render, 32-bit EXR.
Ours is timed at 960x540: F12 with the point light's shadow against the same frame with it off,
interleaved (the map re-used, as while nothing moves), and the six faces' depth pass when it is drawn. Prints a
table, writes DIR/eevee_point_shadows.json; --write-test-data writes EEVEE's region to
tests/data/eevee_point_shadow_region.npz.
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
import numpy as np  # noqa: E402

from helpers import point_shadow_cases as cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

TIMING_SIZE = (960, 540)


def f12(scene, engine: str, folder: Path) -> np.ndarray:
    """(H, W, 4) linear F12 image of `engine`, row 0 at the top."""
    scene.render.engine = engine
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    scene.render.filepath = str(folder / f"{engine.lower()}.exr")
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(scene.render.filepath)
    try:
        pixels = np.empty(image.size[0] * image.size[1] * 4, np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(image.size[1], image.size[0], 4)[::-1]
    finally:
        bpy.data.images.remove(image)


def main(argv) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--write-test-data", action="store_true")
    args = parser.parse_args(argv)
    sd.register()
    folder = Path(tempfile.mkdtemp())
    scene = bpy.data.scenes["Scene"]  # Blender's startup scene
    scene.render.resolution_x, scene.render.resolution_y = cases.SIZE
    scene.render.resolution_percentage = 100
    floor = cases.add_floor(scene)
    cube = scene.objects["Cube"]
    result = {}
    regions = {}
    for label, engine in (("EEVEE", compat.EEVEE_ENGINE), ("Shader Demo", "SHADERDEMO")):
        with_shadow, without_shadow = cases.render_both(scene, cube, lambda s: f12(s, engine, folder))
        regions[label] = cases.shadow_region(with_shadow, without_shadow)
        lower = f12(scene, engine, folder)[cases.SIZE[1] // 2:, :, :3].mean()
        result[label] = {"shadow_pixels": int(regions[label].sum()), "lower_half_mean": float(lower)}
    both = regions["EEVEE"] & regions["Shader Demo"]
    either = regions["EEVEE"] | regions["Shader Demo"]
    result["iou"] = float(both.sum() / max(either.sum(), 1))
    times = {"shadow": [], "no_shadow": []}
    light = scene.objects["Light"].data
    scene.render.resolution_x, scene.render.resolution_y = TIMING_SIZE
    for _ in range(5):
        for key, use in (("shadow", True), ("no_shadow", False)):
            light.use_shadow = use
            start = time.perf_counter()
            f12(scene, "SHADERDEMO", folder)
            times[key].append((time.perf_counter() - start) * 1000.0)
    light.use_shadow = True
    depth_ms = []
    for _ in range(3):  # the six faces' depth pass, drawn again (the map is otherwise re-used while nothing moves)
        sd.render.renderer.get_renderer().forget_scene_data()
        f12(scene, "SHADERDEMO", folder)
        depth_ms.append(sd.last_frame_stats()["ms"]["shadow_depth:Light"])
    result["depth_pass_ms"] = statistics.median(depth_ms)
    result["f12_ms"] = {key: statistics.median(v) for key, v in times.items()}
    result["f12_ms_spread"] = {key: [min(v), max(v)] for key, v in times.items()}
    bpy.data.objects.remove(floor)

    box_scene = bpy.data.scenes.new("point_box")
    box_scene.shaderdemo.sampling.render_samples = 1
    cases.box_scene(box_scene)
    for label, engine in (("EEVEE", compat.EEVEE_ENGINE), ("Shader Demo", "SHADERDEMO")):
        result[label]["under_box"] = float(f12(box_scene, engine, folder)[..., :3].mean())

    print(f"Startup scene + floor at {cases.SIZE[0]}x{cases.SIZE[1]}: shadow region IoU {result['iou']:.3f}")
    print("| | shadow pixels | lower-half mean | floor under the box |")
    print("|---|---|---|---|")
    for label in ("EEVEE", "Shader Demo"):
        r = result[label]
        print(f"| {label} | {r['shadow_pixels']} | {r['lower_half_mean']:.4f} | {r['under_box']:.4f} |")
    print(f"Shader Demo F12 at {TIMING_SIZE[0]}x{TIMING_SIZE[1]} with the point light's shadow "
          f"{result['f12_ms']['shadow']:.0f} ms, without "
          f"{result['f12_ms']['no_shadow']:.0f} ms (medians of 5, the map re-used); its six faces' depth pass "
          f"{result['depth_pass_ms']:.0f} ms when drawn")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eevee_point_shadows.json").write_text(json.dumps(result, indent=2))
    if args.write_test_data:
        np.savez_compressed(REPO / "tests" / "data" / "eevee_point_shadow_region.npz", region=regions["EEVEE"])
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
