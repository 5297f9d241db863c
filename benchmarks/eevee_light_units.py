"""EEVEE's brightness of every light-unit case, against ours in the Blender units: the reference numbers
tests/test_light_units.py holds (EEVEE is not run by the tests).

    .venv/bin/python benchmarks/eevee_light_units.py [--out DIR] [--cycles]

Each case (tests/light_unit_cases.py) is one light over a white diffuse plane (Principled BSDF,
roughness 1, Specular IOR Level 0, black World, Standard view transform): suns at three strengths
and three incidence angles; point and spot lights at three powers, three distances and three
incidence angles; a spot at its cone's centre, half-way, the start of its blend, mid-blend and
near its rim; and a uniform World alone. An 8x8 EEVEE render (1 sample, light threshold 1e-6)
of a 1 cm orthographic view of the plane's origin is saved as 32-bit EXR; its mean is EEVEE's
value. The same scene is then rendered by Shader Demo (Light Units: Blender). Prints a table
with the analytic value of Blender's units and the Python constants for the test; writes
DIR/eevee_light_units.json. With --cycles, Cycles (64 samples) too, for a third opinion.
--pictures DIR writes the manual's (docs/manual.md) pictures of both unit systems instead.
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

from helpers import light_unit_cases as cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402

WORLD_CASE = {"kind": "WORLD", "color": (0.2, 0.3, 0.4), "strength": 1.5, "label": "world (0.2, 0.3, 0.4) x 1.5"}


def engine_value(scene, engine: str, folder: Path) -> np.ndarray:
    """Mean rgb of the 8x8 render of `engine`, read back from a 32-bit EXR (linear, no view transform)."""
    scene.render.engine = engine
    path = folder / f"{engine.lower()}.exr"
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGB"
    scene.render.filepath = str(path)
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(path))
    try:
        pixels = np.empty(image.size[0] * image.size[1] * image.channels, np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(-1, image.channels)[:, :3].mean(axis=0).astype(np.float64)
    finally:
        bpy.data.images.remove(image)


def set_world(scene, color, strength: float) -> None:
    world = scene.world
    world.color = color
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (*color, 1.0)
    background.inputs["Strength"].default_value = strength


def linear_render(scene, engine: str, width: int, height: int, folder: Path) -> np.ndarray:
    """An (H, W, 4) linear image of `engine`'s F12 render, row 0 at the top (through a 32-bit EXR)."""
    render = scene.render
    kept = (render.engine, render.resolution_x, render.resolution_y, render.resolution_percentage, render.filepath)
    settings = scene.render.image_settings
    formats = (settings.file_format, settings.color_depth, settings.color_mode)
    render.engine, render.resolution_x, render.resolution_y, render.resolution_percentage = engine, width, height, 100
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    render.filepath = str(folder / "picture.exr")
    try:
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(write_still=True)
    finally:
        render.engine, render.resolution_x, render.resolution_y, render.resolution_percentage, render.filepath = kept
        settings.file_format, settings.color_depth, settings.color_mode = formats
    image = bpy.data.images.load(str(folder / "picture.exr"))
    try:
        pixels = np.empty(image.size[0] * image.size[1] * 4, np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(height, width, 4)[::-1].copy()
    finally:
        bpy.data.images.remove(image)


def pictures(folder: Path, width: int = 384, height: int = 216) -> None:
    """docs/light_units_blender.png: Blender's startup scene by EEVEE, by us in the Blender units and in the
    Original units; docs/light_units_original.png: the shadows demo as built (Original) and in Blender units."""
    folder.mkdir(parents=True, exist_ok=True)
    startup = bpy.data.scenes["Scene"]  # Blender's factory startup scene, as `import bpy` loads it
    startup.eevee.taa_render_samples = 16
    with tempfile.TemporaryDirectory() as temp:
        eevee = linear_render(startup, "BLENDER_EEVEE", width, height, Path(temp))
    blender_units = sd.render_image(startup, width, height)
    startup.shaderdemo.light_units = "ORIGINAL"
    original_units = sd.render_image(startup, width, height)
    startup.shaderdemo.property_unset("light_units")
    sheet = sd.image_io.contact_sheet([("EEVEE", eevee), ("Shader Demo, Blender units", blender_units),
                                       ("Shader Demo, Original units", original_units)], columns=3)
    sd.image_io.save_png(sheet, folder / "light_units_blender.png", startup)
    demo = sd.demos.demo_scene("SHADOWS")
    as_built = sd.render_image(demo, width, height)
    demo.shaderdemo.light_units = "BLENDER"
    in_blender_units = sd.render_image(demo, width, height)
    demo.shaderdemo.light_units = "ORIGINAL"
    sheet = sd.image_io.contact_sheet([("Shadows demo, Original units", as_built),
                                       ("the same, Blender units", in_blender_units)], columns=2)
    sd.image_io.save_png(sheet, folder / "light_units_original.png", demo)
    print(f"wrote {folder / 'light_units_blender.png'} and {folder / 'light_units_original.png'}")


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--cycles", action="store_true", help="also render every case with Cycles (64 samples)")
    parser.add_argument("--cases", help="only the cases whose label contains this text")
    parser.add_argument("--pictures", help="write the manual's two pictures of the units into this folder and stop")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    if args.pictures:
        pictures(Path(args.pictures))
        sd.unregister()
        return 0
    scene = bpy.data.scenes.new("eevee_light_units")
    cases.plane_scene(scene)
    scene.eevee.taa_render_samples = 1
    scene.eevee.light_threshold = 1e-6  # no influence cut-off at these distances
    scene.cycles.samples = 64
    scene.shaderdemo.light_units = "BLENDER"
    rows = []
    with tempfile.TemporaryDirectory() as folder:
        for case in [c for c in [*cases.cases(), WORLD_CASE] if not args.cases or args.cases in c["label"]]:
            if case["kind"] == "WORLD":
                set_world(scene, case["color"], case["strength"])
                light = None
                expected_rgb = np.array(case["color"]) * case["strength"]
            else:
                light = cases.add_light(scene, case)
                expected_rgb = np.full(3, cases.analytic(case))
            start = time.perf_counter()
            eevee_rgb = engine_value(scene, "BLENDER_EEVEE", Path(folder))
            eevee_ms = (time.perf_counter() - start) * 1000.0
            ours_rgb = sd.render_image(scene)[..., :3].reshape(-1, 3).mean(axis=0).astype(np.float64)
            eevee, ours, expected = float(eevee_rgb.mean()), float(ours_rgb.mean()), float(expected_rgb.mean())
            row = {**case, "eevee": eevee, "ours": ours, "analytic": expected, "eevee_ms": eevee_ms,
                   "eevee_rgb": eevee_rgb.tolist(), "ours_rgb": ours_rgb.tolist()}
            if args.cycles:
                row["cycles"] = float(engine_value(scene, "CYCLES", Path(folder)).mean())
            rows.append(row)
            print(f"{case['label']:42} EEVEE {eevee:9.5f}  ours {ours:9.5f}  analytic {expected:9.5f}  "
                  f"ours/EEVEE {ours / max(eevee, 1e-12):.4f}" + (f"  Cycles {row['cycles']:.5f}" if args.cycles
                                                                   else ""), flush=True)
            if light is not None:
                data = light.data
                bpy.data.objects.remove(light)
                bpy.data.lights.remove(data)
            else:
                set_world(scene, (0.0, 0.0, 0.0), 1.0)
    worst = max(abs(r["ours"] / r["eevee"] - 1.0) for r in rows if r["eevee"] > 1e-6)
    print(f"\n{len(rows)} cases; largest |ours / EEVEE - 1| = {worst:.4f}\n")
    print("| light | EEVEE | ours (Blender units) | ours / EEVEE | Blender's formula |")
    print("|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['label']} | {r['eevee']:.4f} | {r['ours']:.4f} | {r['ours'] / max(r['eevee'], 1e-12):.4f} | "
              f"{r['analytic']:.4f} |")
    print("\n# EEVEE's values, for tests/test_light_units.py (label -> value; rgb for the World)")
    print("EEVEE = {")
    for r in rows:
        value = f"({', '.join(f'{v:.6g}' for v in r['eevee_rgb'])})" if r["kind"] == "WORLD" else f"{r['eevee']:.6g}"
        print(f"    {r['label']!r}: {value},")
    print("}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eevee_light_units.json").write_text(json.dumps({
        "blender": bpy.app.version_string, "gpu": __import__("gpu").platform.renderer_get(), "rows": rows},
        indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
