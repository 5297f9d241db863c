"""Draw order of the opaque surfaces (effects/lit/draw_order.py) on an overdrawn scene: 8 subdivided
Suzannes in a row towards the camera (made in a shuffled order), 16 point lights reaching every one of
them, 960x540, 1 sample, Blender units, no shadows. The rules' frames interleaved in one process: the
snapshot's order ("unsorted"), front to back with each variant's group on its own (what a pass of
more than draw_order.INTERLEAVE_UP_TO objects does), back to front, and front to back across the
variants (a pass of up to that many); `--rim` puts a rim light on every other Suzanne (two
variants) for the last comparison to mean something. `--spread N` draws N small spheres instead, each
at its own depth and hiding none (rims on every other): what interleaving the variants costs where the
order saves nothing (a shader bind for every object).

    .venv/bin/python benchmarks/bench_draw_order.py [--rounds 5] [--frames 3] [--levels 2] [--rim] [--spread N] [--out DIR]

Prints the fragments a pixel (each Suzanne's covered pixels summed over their union), a table (the
surface pass's GPU-synced ms and the F12's wall ms: the median and spread of the rounds' medians,
the fastest frame; the objects each rule moved) and the images' largest difference
from the unsorted one; writes DIR/bench_draw_order.json (with --spread: bench_draw_order_spread.json).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))

import bpy  # noqa: E402
import numpy as np  # noqa: E402

import checkouts  # noqa: E402  (benchmarks/ is the script's folder)
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.effects.lit import draw_order  # noqa: E402

ALWAYS = 1 << 30
# name -> (draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO): 0 orders each variant's group within itself
RULES = {"unsorted": (draw_order.SNAPSHOT, 0), "front_to_back": (draw_order.FRONT_TO_BACK, 0),
         "back_to_front": (draw_order.BACK_TO_FRONT, 0), "front_to_back_across": (draw_order.FRONT_TO_BACK, ALWAYS)}
MADE = (3, 7, 0, 5, 2, 6, 1, 4)  # the order the Suzannes are made in (0 nearest the camera)


def suzanne_mesh(levels: int):
    """Suzanne smoothed by a Subdivision Surface of `levels`, baked into a mesh of its own."""
    import bmesh

    mesh = bpy.data.meshes.new("Suzanne")
    bm = bmesh.new()
    bmesh.ops.create_monkey(bm)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    holder = bpy.data.objects.new("SuzanneBase", mesh)
    bpy.context.scene.collection.objects.link(holder)
    modifier = holder.modifiers.new("Subdivision", "SUBSURF")
    modifier.levels = modifier.render_levels = levels
    depsgraph = bpy.context.evaluated_depsgraph_get()
    baked = bpy.data.meshes.new_from_object(holder.evaluated_get(depsgraph))
    bpy.data.objects.remove(holder)
    return baked


def build_scene(width: int, height: int, levels: int, rim: bool):
    scene = checkouts.camera_scene(bpy, "bench_draw_order", width, (0.0, -6.0, 0.4), (math.radians(88), 0.0, 0.0))
    scene.render.resolution_y, scene.render.resolution_percentage = height, 100
    scene.eevee.light_threshold = 0.0  # every light in every object's list: 16 lights a fragment
    mesh = suzanne_mesh(levels)
    material = bpy.data.materials.new("Grey")
    material.diffuse_color = (0.7, 0.7, 0.7, 1.0)
    mesh.materials.append(material)
    objects = []
    for made in MADE:
        ob = bpy.data.objects.new(f"Suzanne{made}", mesh)
        ob.location = (0.35 * math.sin(made * 1.7), 2.2 * made, 0.25 * math.cos(made * 1.3))
        ob.scale = (1.0 + 0.25 * made,) * 3  # the farther, the larger: each covers much of the view
        ob.shaderdemo.rim.enabled = rim and made % 2 == 1
        scene.collection.objects.link(ob)
        objects.append(ob)
    for index in range(16):
        data = bpy.data.lights.new(f"L{index}", "POINT")
        data.energy, data.use_shadow = 20.0, False
        light = bpy.data.objects.new(f"L{index}", data)
        angle = 2.0 * math.pi * index / 16
        light.location = (4.0 * math.cos(angle), 2.0 * (index % 8) - 4.0, 3.0 * math.sin(angle) + 1.0)
        scene.collection.objects.link(light)
    return scene, objects


def spread_scene(scene, objects, count: int):
    """`count` small spheres in place of the Suzannes: a diagonal receding from the camera, each apart
    from the others in depth and on the screen, rims on every other."""
    import bmesh

    bpy.data.batch_remove(objects)
    mesh = bpy.data.meshes.new("Small")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=8, radius=0.04)
    bm.to_mesh(mesh)
    bm.free()
    out = []
    for index in range(count):
        ob = bpy.data.objects.new(f"Small{index}", mesh)
        column, row = index % 32, index // 32
        ob.location = (-1.6 + 0.1 * column, 0.1 * index, -0.9 + 0.25 * row)
        ob.shaderdemo.rim.enabled = index % 2 == 1
        scene.collection.objects.link(ob)
        out.append(ob)
    return out


def fragments_a_pixel(scene, objects) -> float:
    """Each object's covered pixels (drawn alone) summed, over the pixels any of them covers."""
    covered = []
    for ob in objects:
        for other in objects:
            other.hide_render = other is not ob
        covered.append(sd.render_image(scene)[..., 3] > 0.0)
    for ob in objects:
        ob.hide_render = False
    union = np.logical_or.reduce(covered)
    return float(sum(c.sum() for c in covered) / max(union.sum(), 1))


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=5)
    parser.add_argument("--frames", type=int, default=3)
    parser.add_argument("--levels", type=int, default=2)
    parser.add_argument("--width", type=int, default=960)
    parser.add_argument("--height", type=int, default=540)
    parser.add_argument("--rim", action="store_true")
    parser.add_argument("--spread", type=int, default=0)
    parser.add_argument("--out", default=str(REPO / "out" / "benchmarks"))
    args = parser.parse_args(argv)
    kept = draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO
    sd.register()
    sd.blender.gpu_context.ensure()
    scene, objects = build_scene(args.width, args.height, args.levels, args.rim)
    if args.spread:
        objects = spread_scene(scene, objects, args.spread)
    scene.shaderdemo.use_background_override = True
    scene.shaderdemo.background_color = (0.0, 0.0, 0.0, 0.0)  # alpha 0 where nothing is drawn
    fragments = fragments_a_pixel(scene, objects) if len(objects) <= 16 else float("nan")
    images, moved = {}, {}
    surface: dict[str, list] = {name: [] for name in RULES}
    f12: dict[str, list] = {name: [] for name in RULES}
    for name, (rule, interleave) in RULES.items():  # warm-up: compiles, uploads
        draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO = rule, interleave
        images[name] = sd.render_image(scene)
        stats = sd.last_frame_stats()
        moved[name] = stats["draw_order_passes"]["lit_objects"]
        triangles = stats["pass_triangles"].get("lit_objects")
    rounds = []
    for round_index in range(args.rounds):
        medians = {}
        for name in RULES:
            surface_ms, f12_ms = [], []
            draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO = RULES[name]
            for _ in range(args.frames):
                start = time.perf_counter()
                sd.render_image(scene)
                f12_ms.append((time.perf_counter() - start) * 1000.0)
                surface_ms.append(sd.last_frame_stats()["ms"]["lit_objects"])
            surface[name] += surface_ms
            f12[name] += f12_ms
            medians[name] = {"surface_ms": statistics.median(surface_ms), "f12_ms": statistics.median(f12_ms)}
        rounds.append(medians)
        print(f"round {round_index + 1}: " + ", ".join(f"{n} {m['surface_ms']:.0f}/{m['f12_ms']:.0f}"
                                                      for n, m in medians.items()), flush=True)
    load = os.getloadavg()
    print(f"\n{len(objects)} objects, {triangles} triangles, {fragments:.2f} fragments a pixel, "
          f"{args.width}x{args.height}; load average {load[0]:.1f} {load[1]:.1f} {load[2]:.1f}")
    print("\n| rule | surface pass ms: median of rounds | spread | fastest | F12 ms: median | spread | "
          "objects moved | shader binds | surface pass vs unsorted |")
    print("|---|---|---|---|---|---|---|---|---|")
    table = {}
    base = statistics.median(r["unsorted"]["surface_ms"] for r in rounds)
    for name in RULES:
        s = [r[name]["surface_ms"] for r in rounds]
        f = [r[name]["f12_ms"] for r in rounds]
        diff = float(np.abs(images[name] - images["unsorted"]).max())
        table[name] = {"surface_ms": statistics.median(s), "surface_spread": [min(s), max(s)],
                       "surface_min_ms": min(surface[name]), "f12_ms": statistics.median(f), "f12_spread": [min(f), max(f)],
                       **moved[name], "max_image_difference": diff}
        print(f"| {name} | {statistics.median(s):.1f} | {min(s):.1f}-{max(s):.1f} | {min(surface[name]):.1f} "
              f"| {statistics.median(f):.0f} | {min(f):.0f}-{max(f):.0f} | {moved[name]['moved']} "
              f"| {moved[name]['shader_binds']} | {statistics.median(s) / base:.2f}x |")
    print(f"largest difference from the unsorted image: {max(t['max_image_difference'] for t in table.values()):g}")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / ("bench_draw_order_spread.json" if args.spread else "bench_draw_order.json")).write_text(json.dumps(
        {"args": vars(args), "fragments_a_pixel": fragments, "triangles": triangles, "load_average": load,
         "rounds": rounds, "table": table}, indent=2))
    draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO = kept
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
