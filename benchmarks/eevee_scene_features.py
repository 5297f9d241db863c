"""EEVEE's and Workbench's images of scene features (tests/helpers/scene_feature_cases.py), next to ours:
the numbers tests/scene/test_scene_features.py holds (neither engine is run by the tests).

    .venv/bin/python benchmarks/eevee_scene_features.py [--out DIR] [--only NAME] [--write-test-data]

Every case is rendered by EEVEE, Workbench and Shader Demo at one unjittered sample (filter 0,
32-bit EXR read back): point clouds of small and varying radii (covered share of the frame, and the
IoU of the covered pixels with Workbench's), Backface Culling, Show Backface, Shadow Backface
Culling, the view layer's Material Override, volume-only materials, a fog box, Mesh to Volume,
particle hair (covered share), an Image Texture whose file is missing, the view layer's World
Override, Sky and Surfaces, and a default Principled's highlight (which ours does not draw). Prints a table and the
constants for the test; writes DIR/eevee_scene_features.json, and with --write-test-data the covered
pixels of Workbench's point-cloud images into tests/data/scene_features.json (the test's IoU
reference).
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

from helpers import scene_feature_cases as cases  # noqa: E402
from helpers.renders import render_to_exr  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402

ENGINES = {"eevee": compat.EEVEE_ENGINE, "workbench": "BLENDER_WORKBENCH", "ours": "SHADERDEMO"}


def rounded(values) -> list:
    return np.round(np.asarray(values, dtype=np.float64), 5).tolist()


def case_table(folder: Path) -> dict:
    """name -> (builder(scene), measure(image) -> a list of numbers, keep the covered pixels)."""
    mean = lambda image: rounded(image.reshape(-1, 4).mean(axis=0))  # noqa: E731
    covered = lambda image: [round(float(cases.coverage(image).mean()), 6)]  # noqa: E731
    table = {name: (build, covered, True) for name, build in cases.POINT_CASES.items()}
    table.update({
        "backface away, culled": (lambda s: cases.backface(s, True, False), mean, False),
        "backface away, not culled": (lambda s: cases.backface(s, False, False), mean, False),
        "backface facing, culled": (lambda s: cases.backface(s, True, True), mean, False),
        "backface mirrored, culled": (lambda s: cases.backface(s, True, True, mirrored=True), mean, False),
        "show backface on": (lambda s: cases.show_backface_sphere(s, True), lambda i: rounded(cases.centre(i)), False),
        "show backface off": (lambda s: cases.show_backface_sphere(s, False), lambda i: rounded(cases.centre(i)), False),
        "shadow culling on": (lambda s: cases.shadow_culling(s, True), lambda i: rounded(cases.centre(i)), False),
        "shadow culling off": (lambda s: cases.shadow_culling(s, False), lambda i: rounded(cases.centre(i)), False),
        "material override": (cases.material_override, lambda i: rounded(cases.thirds(i)), False),
        "volume cube": (cases.volume_cube, lambda i: rounded(cases.centre(i)), False),
        "fog box": (cases.fog_box, lambda i: rounded(cases.centre(i)), False),
        "mesh to volume": (cases.mesh_to_volume, lambda i: rounded(cases.centre(i)), False),
        "particle hair": (cases.particle_hair, covered, False),
        "missing image": (lambda s: cases.missing_image(s, folder), lambda i: rounded(cases.centre(i)), False),
        "world override": (cases.world_override, lambda i: rounded(cases.corner_and_centre(i)), False),
        "no sky": (cases.no_sky, lambda i: rounded(cases.corner_and_centre(i)), False),
        "no surfaces": (cases.no_surfaces, lambda i: rounded(cases.corner_and_centre(i)), False),
        "default principled": (cases.default_principled, lambda i: rounded(cases.centre(i)), False),
    })
    return table


def render(scene, engine: str, folder: Path) -> np.ndarray:
    scene.render.engine = engine
    return render_to_exr(scene, folder / f"{engine.lower()}.exr", as_active=True).astype(np.float64)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None)
    parser.add_argument("--only", default=None, help="run only the cases whose name contains this")
    parser.add_argument("--write-test-data", action="store_true")
    args = parser.parse_args()
    sd.register()
    folder = Path(tempfile.mkdtemp())
    results, masks = {}, {}
    for name, (build, measure, keep_mask) in case_table(folder).items():
        if args.only is not None and args.only not in name:
            continue
        scene = bpy.data.scenes.new(name)
        build(scene)
        images = {label: render(scene, engine, folder) for label, engine in ENGINES.items()}
        row = {label: measure(image) for label, image in images.items()}
        stats = sd.last_frame_stats()
        row["ours_warnings"] = stats.get("warnings", [])
        row["ours_skipped"] = stats.get("skipped", [])
        if keep_mask:
            reference = cases.coverage(images["workbench"])
            row["iou_with_workbench"] = {label: round(cases.iou(cases.coverage(images[label]), reference), 4)
                                         for label in ("eevee", "ours")}
            masks[name] = {"shape": list(reference.shape), "workbench": cases.pack_mask(reference)}
        results[name] = row
        print(f"{name:28s} EEVEE {row['eevee']}  Workbench {row['workbench']}  ours {row['ours']}"
              + (f"  IoU with Workbench {row['iou_with_workbench']}" if keep_mask else ""), flush=True)
    print("\nEEVEE = {  # benchmarks/eevee_scene_features.py")
    for name, row in results.items():
        print(f"    {name!r}: {row['eevee']},")
    print("}\nWORKBENCH = {")
    for name, row in results.items():
        print(f"    {name!r}: {row['workbench']},")
    print("}")
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "eevee_scene_features.json").write_text(json.dumps(
            {"blender": bpy.app.version_string, "cases": results}, indent=1))
    if args.write_test_data:
        path = REPO / "tests" / "data" / "scene_features.json"
        path.write_text(json.dumps({"blender": bpy.app.version_string, "masks": masks}, indent=1, sort_keys=True))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
