"""What Principled shading costs a sample against today's Lambert: the surface pass's GPU-synced
milliseconds on one scene with its materials Diffuse BSDFs (Lambert: no Principled shader compiled),
Principled (GGX from every light and the World) in the Blender units, Principled with its Roughness and
Metallic from a glTF-style ORM image (Separate Color, effects/principled_maps), and Principled in the
Original units (Lambert again); this checkout against another's (the "before", e.g. a checkout of main) in
interleaved rounds of separate processes, the variants interleaved frame by frame inside each.

    .venv/bin/python benchmarks/bench_principled.py [--before DIR] [--rounds 3] [--frames 7] [--size 512]

The scene: benchmarks/bench_light_terms.py's (16 UV spheres of 2k triangles on a floor, 3 suns, one
shadowed, a shadowed spot and 4 point lights, 1 sample), the spheres' materials alternating metallic
0 and 1 at roughness 0.3. Prints the median and the spread (fastest, slowest) of `lit_objects` per
variant; writes DIR/bench_principled.json.
"""

from __future__ import annotations

import statistics
import sys
from pathlib import Path

import checkouts  # benchmarks/ is the script's folder

VARIANTS = ("lambert", "principled", "principled orm map", "original units")


def set_variant(scene, materials, variant: str) -> None:
    for material in materials:
        tree = material.node_tree
        principled = next(n for n in tree.nodes if n.type == "BSDF_PRINCIPLED")
        separate = next(n for n in tree.nodes if n.type == "SEPARATE_COLOR")
        for name, channel in (("Roughness", "Green"), ("Metallic", "Blue")):
            if variant == "principled orm map":
                tree.links.new(separate.outputs[channel], principled.inputs[name])
            else:
                for link in list(principled.inputs[name].links):
                    tree.links.remove(link)
        output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
        surface = next(n for n in tree.nodes if n.type == ("BSDF_DIFFUSE" if variant == "lambert" else "BSDF_PRINCIPLED"))
        tree.links.new(surface.outputs[0], output.inputs["Surface"])
    scene.shaderdemo.light_units = "ORIGINAL" if variant == "original units" else "BLENDER"


def run_one(repo: str, frames: int, size: int) -> dict:
    """In this process: each variant's lit_objects milliseconds, frame by frame in turn, with `repo`'s add-on."""
    sys.path.insert(0, repo)
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    import warnings

    import bpy
    import numpy as np

    import shaderdemo_addon as sd
    from bench_light_terms import build_scene  # noqa: E402 (the same scene)

    sd.register()
    sd.blender.gpu_context.ensure()
    scene, objects, _ = build_scene(bpy, size)
    orm = bpy.data.images.new("ORM", 64, 64, alpha=False)
    orm.colorspace_settings.name = "Non-Color"
    texels = np.random.default_rng(1).uniform(0.0, 1.0, (64, 64, 4)).astype(np.float32)
    orm.pixels.foreach_set(texels.ravel())
    orm.pack()
    materials = []
    for index, ob in enumerate(objects):
        material = bpy.data.materials.new(f"P{index}")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            material.use_nodes = True
        principled = next(n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED")
        principled.inputs["Metallic"].default_value = float(index % 2)
        principled.inputs["Roughness"].default_value = 0.3
        material.node_tree.nodes.new("ShaderNodeBsdfDiffuse")
        image = material.node_tree.nodes.new("ShaderNodeTexImage")
        image.image = orm
        separate = material.node_tree.nodes.new("ShaderNodeSeparateColor")
        material.node_tree.links.new(image.outputs["Color"], separate.inputs["Color"])
        ob.data.materials.append(material)
        materials.append(material)

    def lit_ms():
        sd.render_image(scene)
        return sd.last_frame_stats()["ms"].get("lit_objects", float("nan"))

    times: dict[str, list] = {v: [] for v in VARIANTS}
    for variant in VARIANTS:  # warm-up: compiles, uploads, shadow maps
        set_variant(scene, materials, variant)
        lit_ms()
    for _ in range(frames):
        for variant in VARIANTS:
            set_variant(scene, materials, variant)
            times[variant].append(lit_ms())
    sd.unregister()
    return times


def main(argv: list[str]) -> int:
    args = checkouts.arguments(__doc__, argv)
    if checkouts.print_child_result(run_one, args):
        return 0
    runs: dict[str, dict] = {name: {v: [] for v in VARIANTS} for name in checkouts.checkouts(args)}
    for round_index, name, result in checkouts.rounds(__file__, args):
        for variant, values in result.items():
            runs[name][variant] += values
        print(f"round {round_index + 1} {name} done", flush=True)
    print("\n| checkout | materials | lit_objects ms: median | fastest | slowest |")
    print("|---|---|---|---|---|")
    table = {}
    for name, variants in runs.items():
        for variant, values in variants.items():
            table[f"{name} {variant}"] = {"median": statistics.median(values), "min": min(values), "max": max(values)}
            print(f"| {name} | {variant} | {statistics.median(values):.1f} | {min(values):.1f} | {max(values):.1f} |")
    checkouts.write_json(args, "bench_principled.json", {"runs": runs, "table": table})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
