"""EEVEE's pixels for every node-material case (tests/material_cases.py), next to ours: the reference
numbers tests/test_materials.py holds (EEVEE is not run by the tests), and what reading a material's
node tree costs per frame.

    .venv/bin/python benchmarks/eevee_materials.py [--out DIR] [--picture docs/materials_eevee.png]

Each case is rendered 32x32 by EEVEE (16 samples, filter 0, Standard view transform, 32-bit EXR)
and by Shader Demo (Blender light units); prints both, the largest difference, and the constants for
the test; writes DIR/eevee_materials.json. --picture writes the manual's side-by-side picture of a
few node materials (ours left, EEVEE right; `--only picture` renders no case).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "tests"))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

from helpers import material_cases as cases  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.core import compat  # noqa: E402
from shaderdemo_addon.scene import boundary, materials  # noqa: E402


def render(scene, engine: str, folder: Path) -> np.ndarray:
    """(H, W, 4) linear RGBA of an F12 render, row 0 at the top, read back from a 32-bit EXR."""
    scene.render.engine = engine
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    path = folder / f"{engine.lower()}.exr"
    scene.render.filepath = str(path)
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(str(path))
    try:
        w, h = image.size
        pixels = np.empty(w * h * 4, np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(h, w, 4)[::-1].astype(np.float64)
    finally:
        bpy.data.images.remove(image)


def measured(image: np.ndarray, kind: str) -> list:
    if kind == "mean":
        return [round(float(v), 5) for v in image.reshape(-1, 4).mean(axis=0)]
    return np.round(cases.grid_means(image)[..., :3], 5).tolist()


def new_scene(name: str):
    scene = bpy.data.scenes.new(name)
    scene.eevee.taa_render_samples = 16
    return scene


def read_cost(material, repeats: int = 200) -> float:
    """Milliseconds to read one material's look (a new boundary.Report each time: no cache)."""
    start = time.perf_counter()
    for _ in range(repeats):
        materials.material_look(material, boundary.Report())
    return (time.perf_counter() - start) * 1000.0 / repeats


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--out", default=None)
    parser.add_argument("--picture", default=None)
    parser.add_argument("--only", default=None, help="run only the cases whose name contains this")
    args = parser.parse_args()
    sd.register()
    folder = Path(tempfile.mkdtemp())
    table, costs = {}, {}
    names = [n for n in list(cases.CASES) + ["blended 0.3"] if args.only is None or args.only in n]
    for name in names:
        scene = new_scene(name)
        if name == "blended 0.3":
            cases.blended_scene(scene)
            kind, material = "blend", bpy.data.materials["Glass red"]
        else:
            _, material = cases.build_case(scene, name)
            kind = cases.CASES[name][2]
        ours_image, eevee_image = render(scene, "SHADERDEMO", folder), render(scene, compat.EEVEE_ENGINE, folder)
        if kind == "blend":  # the left half (red over the film) and the right (red over green)
            ours = [np.round(ours_image[:, : cases.SIZE // 2 - 2].reshape(-1, 4).mean(0), 5).tolist(),
                    np.round(ours_image[:, cases.SIZE // 2 + 2:].reshape(-1, 4).mean(0), 5).tolist()]
            eevee = [np.round(eevee_image[:, : cases.SIZE // 2 - 2].reshape(-1, 4).mean(0), 5).tolist(),
                     np.round(eevee_image[:, cases.SIZE // 2 + 2:].reshape(-1, 4).mean(0), 5).tolist()]
        else:
            ours, eevee = measured(ours_image, kind), measured(eevee_image, kind)
        costs[name] = read_cost(material)
        table[name] = {"eevee": eevee, "ours": ours,
                       "max_difference": float(np.max(np.abs(np.array(eevee) - np.array(ours))))}
        print(f"{name:36s} max |EEVEE - ours| = {table[name]['max_difference']:.4f}   "
              f"read {costs[name]:.3f} ms   EEVEE {eevee if kind != 'grid' else '(grid)'}")
    print("\nEEVEE = {  # benchmarks/eevee_materials.py")
    for name, row in table.items():
        print(f"    {name!r}: {row['eevee']},")
    print("}")
    if args.out:
        Path(args.out).mkdir(parents=True, exist_ok=True)
        (Path(args.out) / "eevee_materials.json").write_text(json.dumps(
            {"blender": bpy.app.version_string, "cases": table, "read_ms": costs}, indent=1))
    if args.picture:
        write_picture(Path(args.picture), folder)


def picture_scene(scene) -> None:
    """A user's node materials side by side: a sphere with an image texture, a Blended red pane in front
    and an emitting cylinder (Principled emission), on a Mix Color floor."""
    import bmesh

    floor = cases.base_scene(scene, uv_scale=4.0)
    floor.scale = (3.0, 3.0, 1.0)
    floor.data.materials.append(_material("Floor", lambda nodes, links, bsdf: cases._mix_color(
        "MULTIPLY", 1.0, (0.9, 0.85, 0.7, 1.0), (0.6, 0.6, 0.6, 1.0))(None, nodes, links, bsdf, None)))

    def add(name, build, location, material):
        mesh = bpy.data.meshes.new(name)
        bm = bmesh.new()
        bm.loops.layers.uv.new("UVMap")  # for calc_uvs
        build(bm)
        bm.to_mesh(mesh)
        bm.free()
        mesh.shade_smooth()
        mesh.materials.append(material)
        ob = bpy.data.objects.new(name, mesh)
        ob.location = location
        scene.collection.objects.link(ob)
        return ob

    textured = _material("Textured", lambda nodes, links, bsdf: links.new(
        cases._image_node(nodes).outputs["Color"], bsdf.inputs["Base Color"]))
    add("Ball", lambda bm: bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=0.7, calc_uvs=True),
        (-0.9, 0.4, 0.7), textured)
    ring = _material("Glow", lambda nodes, links, bsdf: (
        bsdf.inputs["Emission Color"].__setattr__("default_value", (1.0, 0.45, 0.1, 1.0)),
        bsdf.inputs["Emission Strength"].__setattr__("default_value", 1.5)))
    add("Ring", lambda bm: bmesh.ops.create_cone(bm, cap_ends=True, segments=32, radius1=0.45, radius2=0.45, depth=0.3),
        (0.9, 0.6, 0.15), ring)
    glass = _material("Glass", lambda nodes, links, bsdf: (
        bsdf.inputs["Base Color"].__setattr__("default_value", (0.9, 0.1, 0.1, 1.0)),
        bsdf.inputs["Alpha"].__setattr__("default_value", 0.4)))
    glass.surface_render_method = "BLENDED"
    add("Pane", lambda bm: bmesh.ops.create_cube(bm, size=1.0), (0.1, -0.6, 0.5), glass).scale = (1.4, 0.05, 1.0)
    camera = scene.camera
    camera.data.type, camera.data.lens = "PERSP", 35.0
    camera.location, camera.rotation_euler = (0.0, -4.2, 2.6), (math.radians(58), 0.0, 0.0)
    sun = scene.objects["MaterialSun"]
    sun.rotation_euler = (math.radians(30), math.radians(20), 0.0)
    scene.render.resolution_x, scene.render.resolution_y = 160, 112


def _material(name, build):
    material, nodes, links, bsdf, _ = cases.node_material(name)
    build(nodes, links, bsdf)
    return material


def write_picture(path: Path, folder: Path) -> None:
    """Ours | EEVEE of picture_scene(), sRGB, for the manual."""
    scene = new_scene("picture")
    picture_scene(scene)
    ours, eevee = render(scene, "SHADERDEMO", folder), render(scene, compat.EEVEE_ENGINE, folder)
    side = np.concatenate([ours, np.ones((ours.shape[0], 4, 4)), eevee], axis=1)
    image = bpy.data.images.new("picture", side.shape[1], side.shape[0], alpha=True)
    side = np.clip(side, 0.0, 1.0)
    srgb = np.where(side <= 0.0031308, side * 12.92, 1.055 * np.power(side, 1 / 2.4) - 0.055)
    srgb[..., 3] = 1.0
    image.pixels.foreach_set(srgb[::-1].astype(np.float32).ravel())
    image.filepath_raw, image.file_format = str(path), "PNG"
    image.save()
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
