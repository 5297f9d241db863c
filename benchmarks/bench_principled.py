"""What Principled shading costs a sample against today's Lambert: the surface pass's GPU-synced
milliseconds on one scene with its materials Diffuse BSDFs (Lambert: no Principled shader compiled),
Principled (GGX from every light and the World) in the Blender units, and Principled in the Original
units (Lambert again); this checkout against another's (the "before", e.g. a checkout of main) in
interleaved rounds of separate processes, the variants interleaved frame by frame inside each.

    .venv/bin/python benchmarks/bench_principled.py [--before DIR] [--rounds 3] [--frames 7] [--size 512]

The scene: benchmarks/bench_light_terms.py's (16 UV spheres of 2k triangles on a floor, 3 suns, one
shadowed, a shadowed spot and 4 point lights, 1 sample), the spheres' materials alternating metallic
0 and 1 at roughness 0.3. Prints the median and the spread (fastest, slowest) of `lit_objects` per
variant; writes DIR/bench_principled.json.
"""

from __future__ import annotations

import argparse
import json
import statistics
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
VARIANTS = ("lambert", "principled", "original units")


def set_variant(scene, materials, variant: str) -> None:
    for material in materials:
        tree = material.node_tree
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

    import shaderdemo_addon as sd
    from bench_light_terms import build_scene  # noqa: E402 (the same scene)

    sd.register()
    sd.blender.gpu_context.ensure()
    scene, objects, _ = build_scene(bpy, size)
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
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", help="another checkout's folder: its add-on in the alternate processes")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--size", type=int, default=512)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.child:
        print("RESULT " + json.dumps(run_one(args.child, args.frames, args.size)), flush=True)
        return 0
    checkouts = {"after": str(REPO)} if not args.before else {"before": args.before, "after": str(REPO)}
    runs: dict[str, dict] = {name: {v: [] for v in VARIANTS} for name in checkouts}
    for round_index in range(args.rounds):
        for name, repo in checkouts.items():
            done = subprocess.run([sys.executable, __file__, "--child", repo, "--frames", str(args.frames),
                                   "--size", str(args.size)], capture_output=True, text=True, check=True)
            line = next(l for l in done.stdout.splitlines() if l.startswith("RESULT "))
            for variant, values in json.loads(line[len("RESULT "):]).items():
                runs[name][variant] += values
            print(f"round {round_index + 1} {name} done", flush=True)
    print("\n| checkout | materials | lit_objects ms: median | fastest | slowest |")
    print("|---|---|---|---|---|")
    table = {}
    for name, variants in runs.items():
        for variant, values in variants.items():
            table[f"{name} {variant}"] = {"median": statistics.median(values), "min": min(values), "max": max(values)}
            print(f"| {name} | {variant} | {statistics.median(values):.1f} | {min(values):.1f} | {max(values):.1f} |")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "bench_principled.json").write_text(json.dumps({"runs": runs, "table": table}, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
