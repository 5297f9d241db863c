"""EEVEE's brightness of every light-property and light-linking case, against ours in the Blender
units: the reference numbers tests/scene/test_light_properties.py and tests/effects/test_light_linking.py
hold (EEVEE is not run by the tests).

    .venv/bin/python benchmarks/eevee_light_properties.py [--out DIR] [--cases TEXT]

The cases are tests/helpers/light_property_cases.py's: a 1000 W point, a 1000 W spot (3 m up) or a
strength-3 sun straight above light_unit_cases' white plane, with Temperature (800-20000 K, and times
a colour), Exposure, Diffuse and Specular factors (the specular on a black glossy plane, where EEVEE's
value is its specular alone: what the tests hold is how it scales), Custom Distance; a blocker over
the plane with Cast Shadow on and off; and light linking: receiver collections (the floor and a box
under the light) and blocker collections (the blocker), for a sun, a spot and a point, with included,
excluded, child-collection and empty entries. Each is an 8x8 EEVEE render (1 sample, light threshold
1e-6) of a 1 cm orthographic view, read from 32-bit EXR; its mean rgb is EEVEE's value. Cases a
Blender does not have the properties for (Temperature, Exposure before 4.5) are left out. Measured
on 4.2.23 and 4.5.17 too (docs/benchmarks.md): EEVEE 4.2 ignores light linking, and neither 4.x draws
the sun's shadow of this 1 cm view. Prints a table and the Python constants; writes DIR/eevee_light_properties.json.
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

from eevee_light_units import engine_value  # noqa: E402  (benchmarks/ is the script's folder)
from helpers import light_property_cases as cases  # noqa: E402
from helpers import light_unit_cases as unit_cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402


def remove(ob) -> None:
    data = ob.data
    bpy.data.objects.remove(ob)
    bpy.data.lights.remove(data)


def ours_value(scene) -> np.ndarray:
    return sd.render_image(scene)[..., :3].reshape(-1, 3).mean(axis=0).astype(np.float64)


def measure(scene, folder: Path) -> tuple[list, list, float]:
    start = time.perf_counter()
    eevee = engine_value(scene, compat.EEVEE_ENGINE, folder)
    return eevee.tolist(), ours_value(scene).tolist(), (time.perf_counter() - start) * 1000.0


def new_scene(name: str):
    scene = bpy.data.scenes.new(name)
    scene.eevee.taa_render_samples = 1
    scene.eevee.light_threshold = 1e-6  # no influence cut-off at these distances
    if hasattr(scene.eevee, "use_shadows"):
        scene.eevee.use_shadows = True
    scene.shaderdemo.light_units = "BLENDER"
    return scene


def property_rows(folder: Path, only: str | None) -> list[dict]:
    scene = new_scene("eevee_light_properties")
    unit_cases.plane_scene(scene)
    rows = []
    for case in cases.property_cases():
        if (only and only not in case["label"]) or not cases.available(case):
            continue
        cases.set_plane_material(scene, case["material"])
        light = cases.add_property_light(scene, case)
        if case["material"] == "glossy":  # our highlight is the add-on's Blinn-Phong (Light > Spot and Point)
            light.data.shaderdemo.local_lights.use_specular = True
            light.data.shaderdemo.local_lights.specular_strength = 1.0
        eevee, ours, ms = measure(scene, folder)
        tint = tuple(light.data.temperature_color) if case["props"].get("use_temperature") else (1.0, 1.0, 1.0)
        rows.append({"group": "properties", "label": case["label"], "props": case["props"],
                     "material": case["material"], "eevee": eevee, "ours": ours,
                     "analytic": cases.property_analytic(case, tint), "eevee_ms": ms})
        remove(light)
    cases.set_plane_material(scene, "white")
    for case in cases.shadow_cases():
        if only and only not in case["label"]:
            continue
        blocker = cases.add_blocker(scene)
        light = cases.add_shadow_light(scene, case)
        eevee, ours, ms = measure(scene, folder)
        rows.append({"group": "shadow", "label": case["label"], "eevee": eevee, "ours": ours, "eevee_ms": ms})
        remove(light)
        mesh = blocker.data
        bpy.data.objects.remove(blocker)
        bpy.data.meshes.remove(mesh)
    drop(scene)
    return rows


def drop(scene) -> None:
    """Remove the scene and its objects (the next scene's objects take the same names)."""
    objects = list(scene.objects)
    data = [ob.data for ob in objects if ob.data is not None]
    bpy.data.batch_remove(objects)
    bpy.data.batch_remove([d for d in data if d.users == 0])
    bpy.data.scenes.remove(scene)


def linking_rows(folder: Path, only: str | None) -> list[dict]:
    scene = new_scene("eevee_light_linking")
    cases.linking_scene(scene)
    rows = []
    for case in cases.linking_cases():
        for kind in case["kinds"]:
            label = case["labels"][kind]
            if only and only not in label:
                continue
            light = cases.add_linking_light(scene, kind, case["side"])
            made = cases.set_links(scene, light, case["side"], case["links"])
            for probe in ("floor", "box"):
                cases.look_at(scene, probe)
                eevee, ours, ms = measure(scene, folder)
                rows.append({"group": "linking", "label": f"{label} @ {probe}", "eevee": eevee, "ours": ours,
                             "expected_lit": cases.expected_lit(case, probe), "eevee_ms": ms})
            remove(light)
            cases.remove_links(made)
    drop(scene)
    return rows


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--cases", help="only the cases whose label contains this text")
    args = parser.parse_args(argv)
    sd.register()
    sd.blender.gpu_context.ensure()
    with tempfile.TemporaryDirectory() as temp:
        rows = property_rows(Path(temp), args.cases) + linking_rows(Path(temp), args.cases)
    print("| case | EEVEE (rgb) | ours (rgb) | ours / EEVEE (mean) | Blender's rule |")
    print("|---|---|---|---|---|")
    for r in rows:
        eevee, ours = np.array(r["eevee"]), np.array(r["ours"])
        ratio = ours.mean() / eevee.mean() if eevee.mean() > 1e-6 else float("nan")
        rule = r.get("analytic")
        rule = (f"({', '.join(f'{v:.4f}' for v in rule)})" if rule is not None else
                ("lit" if r.get("expected_lit") else "dark") if "expected_lit" in r else "")
        print(f"| {r['label']} | ({', '.join(f'{v:.4f}' for v in eevee)}) | ({', '.join(f'{v:.4f}' for v in ours)}) | "
              f"{ratio:.4f} | {rule} |", flush=True)
    print("\n# EEVEE's values, for the tests (label -> mean rgb)")
    print("EEVEE = {")
    for r in rows:
        print(f"    {r['label']!r}: ({', '.join(f'{v:.6g}' for v in r['eevee'])}),")
    print("}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "eevee_light_properties.json").write_text(json.dumps({
        "blender": bpy.app.version_string, "gpu": __import__("gpu").platform.renderer_get(), "rows": rows},
        indent=2))
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
