"""bench_peers.py's user-like scene and its F12 comparisons at equal samples (see that script's docstring).

The scene: a subdivided Suzanne (Cel, hull outline), a Lit sphere, a 12 m floor, a shadowed sun, an
unshadowed spot and point light, a grey World. Every configuration is an F12 of the same scene, round
by round, so that the machine's load shifts hit all alike.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

import bpy
import bmesh

import shaderdemo_addon as sd
from shaderdemo_addon.core import compat
from shaderdemo_addon.render import sparse_samples
from benchmarks.bench_samples import add_suzanne

REPO = Path(__file__).resolve().parent.parent


class FloorEngine(bpy.types.RenderEngine):
    """The F12 floor: a RenderEngine whose render() writes one flat image (the pipeline alone)."""

    bl_idname = "BENCH_FLOOR"
    bl_label = "F12 floor"

    def render(self, depsgraph):
        scale = depsgraph.scene.render.resolution_percentage / 100.0
        width = int(depsgraph.scene.render.resolution_x * scale)
        height = int(depsgraph.scene.render.resolution_y * scale)
        result = self.begin_result(0, 0, width, height)
        result.layers[0].passes["Combined"].rect.foreach_set([0.5] * (width * height * 4))
        self.end_result(result)


def load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def build(width: int, height: int, levels: int = 3, point_lights: int = 1, name: str = "peers"):
    """The scene at `levels` of subdivision (3: 126k triangles drawn, 5: 1 M) with `point_lights`."""
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    add_suzanne(scene, levels, (-0.8, 0.0, 1.0))
    ball_mesh = bpy.data.meshes.new("Ball")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=64, v_segments=32, radius=0.7)
    bm.to_mesh(ball_mesh)
    bm.free()
    ball_mesh.shade_smooth()
    ball_mesh.materials.append(material("Ball", (0.3, 0.5, 0.8, 1.0)))
    ball = bpy.data.objects.new("Ball", ball_mesh)
    ball.location = (1.4, 0.6, 0.7)
    scene.collection.objects.link(ball)
    floor_mesh = bpy.data.meshes.new("Floor")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=6.0)
    bm.to_mesh(floor_mesh)
    bm.free()
    floor_mesh.materials.append(material("Floor", (0.7, 0.7, 0.7, 1.0)))
    scene.collection.objects.link(bpy.data.objects.new("Floor", floor_mesh))
    light(scene, "Sun", "SUN", 3.0, (0.0, 0.0, 0.0), (40, 0, 30), True)
    light(scene, "Spot", "SPOT", 500.0, (2.5, -2.5, 4.0), (40, 0, 45), False)
    for index in range(point_lights):
        angle = 2.0 * math.pi * index / max(point_lights, 1)
        light(scene, f"Point{index}", "POINT", 300.0, (3.0 * math.cos(angle), 3.0 * math.sin(angle), 2.0), (0, 0, 0),
              False)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location, camera.rotation_euler = (0.0, -6.5, 2.6), (math.radians(72.0), 0.0, 0.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    world = bpy.data.worlds.new("World")
    world.color = (0.05, 0.05, 0.05)
    scene.world = world
    return scene


def material(name: str, color: tuple):
    look = bpy.data.materials.new(name)
    look.diffuse_color = color
    return look


def light(scene, name: str, kind: str, energy: float, location, rotation, shadow: bool) -> None:
    data = bpy.data.lights.new(name, kind)
    data.energy, data.use_shadow = energy, shadow
    ob = bpy.data.objects.new(name, data)
    ob.location, ob.rotation_euler = location, tuple(math.radians(a) for a in rotation)
    scene.collection.objects.link(ob)


# (label, engine, samples, Workbench matched, every pixel shaded)
CONFIGS = (("ours, 1 sample", "SHADERDEMO", 1, False, False),
           ("ours, 8 samples", "SHADERDEMO", 8, False, False),
           ("ours, 8 samples, every pixel shaded", "SHADERDEMO", 8, False, True),
           ("Workbench default, AA off", "BLENDER_WORKBENCH", "OFF", False, False),
           ("Workbench default, 8 samples", "BLENDER_WORKBENCH", "8", False, False),
           ("Workbench matched, AA off", "BLENDER_WORKBENCH", "OFF", True, False),
           ("Workbench matched, 8 samples", "BLENDER_WORKBENCH", "8", True, False),
           ("EEVEE, 1 sample", compat.EEVEE_ENGINE, 1, False, False),
           ("EEVEE, 8 samples", compat.EEVEE_ENGINE, 8, False, False),
           ("F12 floor", "BENCH_FLOOR", 1, False, False))
RATIOS = (("Workbench default, AA off", "ours, 1 sample"), ("Workbench default, 8 samples", "ours, 8 samples"),
          ("Workbench matched, AA off", "ours, 1 sample"), ("Workbench matched, 8 samples", "ours, 8 samples"),
          ("EEVEE, 1 sample", "ours, 1 sample"), ("EEVEE, 8 samples", "ours, 8 samples"),
          ("ours, 8 samples, every pixel shaded", "ours, 8 samples"))


def f12_ms(scene, engine: str, samples, matched: bool = False, every_pixel: bool = False) -> float:
    scene.render.engine = engine
    scene.shaderdemo.sampling.render_samples = samples if engine == "SHADERDEMO" else 1
    scene.display.render_aa = samples if engine == "BLENDER_WORKBENCH" else "8"
    scene.eevee.taa_render_samples = samples if engine == compat.EEVEE_ENGINE else 1
    scene.display.shading.show_shadows = scene.display.shading.show_object_outline = matched
    sparse_samples.ENABLED = not every_pixel
    try:
        start = time.perf_counter()
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render()
        return (time.perf_counter() - start) * 1000.0
    finally:
        sparse_samples.ENABLED = True


def interleaved(scene, configs, rounds: int) -> dict:
    """label -> {median_ms, min_ms, max_ms, runs_ms}: a warm-up each, then `rounds` rounds of all."""
    for config in configs:
        f12_ms(scene, *config[1:])
    times = {config[0]: [] for config in configs}
    for _ in range(rounds):
        for config in configs:
            times[config[0]].append(f12_ms(scene, *config[1:]))
    return {label: {"median_ms": statistics.median(v), "min_ms": min(v), "max_ms": max(v), "runs_ms": v}
            for label, v in times.items()}


def equal_samples(width: int, height: int, rounds: int, only: str = "") -> dict:
    """The table of CONFIGS (or those whose label starts with one of the comma-separated `only`)."""
    configs = [c for c in CONFIGS if not only or any(c[0].startswith(p.strip()) for p in only.split(","))]
    bpy.utils.register_class(FloorEngine)
    try:
        scene = build(width, height)
        before = load()
        rows = interleaved(scene, configs, rounds)
        f12_ms(scene, "SHADERDEMO", 8)
        stats = sd.last_frame_stats()
        after = load()
    finally:
        bpy.utils.unregister_class(FloorEngine)
    ratios = {f"{peer} / {mine}": rows[peer]["median_ms"] / rows[mine]["median_ms"] for peer, mine in RATIOS
              if peer in rows and mine in rows}
    print(f"\nF12 at {width}x{height}, {stats['triangles']:,} triangles an image, median of {rounds} interleaved "
          f"rounds (spread min-max); {before} before, {after} after")
    print("| configuration | F12 ms | spread |")
    print("|---|---|---|")
    for label, row in rows.items():
        print(f"| {label} | {row['median_ms']:.0f} | {row['min_ms']:.0f}-{row['max_ms']:.0f} |")
    print("| ratio | x |\n|---|---|")
    for label, value in ratios.items():
        print(f"| {label} | {value:.2f} |")
    print(f"later samples shade {stats['sparse_samples']['shaded']:.1%} of the pixels")
    return {"rows": rows, "ratios": ratios, "load": [before, after], "triangles": stats["triangles"],
            "sparse_samples": stats["sparse_samples"]}


def curves(rounds: int) -> dict:
    """ours vs Workbench (default and matched) at 8 samples against resolution, triangles and lights."""
    configs = [c for c in CONFIGS if c[0] in ("ours, 8 samples", "Workbench default, 8 samples",
                                              "Workbench matched, 8 samples")]
    out = {}
    cases = [("resolution", f"{w}x{h}", dict(width=w, height=h)) for w, h in ((960, 540), (1920, 1080), (3840, 2160))]
    cases += [("triangles", f"subdivision {n}", dict(levels=n)) for n in (2, 4)]
    cases += [("lights", f"{n} point lights", dict(point_lights=n)) for n in (4, 8)]
    for curve, label, kwargs in cases:
        scene = build(kwargs.pop("width", 960), kwargs.pop("height", 540), name=f"curve {label}", **kwargs)
        rows = interleaved(scene, configs, rounds)
        out.setdefault(curve, []).append({"case": label, "load": load(), **{k: v["median_ms"] for k, v in rows.items()}})
        bpy.data.scenes.remove(scene)
        row = out[curve][-1]
        print(f"  {curve:10} {label:18} ours {row['ours, 8 samples']:7.0f}  Workbench default "
              f"{row['Workbench default, 8 samples']:7.0f}  matched {row['Workbench matched, 8 samples']:7.0f} ms "
              f"({row['load']})", flush=True)
    return out


SUZANNE_TRIANGLES = 968  # Suzanne's triangles before subdivision (x4 a level)


def memory_child(engine: str, triangles: int) -> dict:
    """In a fresh process: the resident memory a scene of ~`triangles` adds after 3 F12s with `engine`,
    over the same scene unsubdivided after 3 F12s (shaders compiled, the engine warm)."""
    sd.register()
    sd.blender.gpu_context.ensure()
    levels = max(1, round(math.log(max(triangles, 1) / SUZANNE_TRIANGLES, 4)))
    samples = "OFF" if engine == "BLENDER_WORKBENCH" else 1
    small = build(960, 540, levels=0, name="small")
    for _ in range(3):
        f12_ms(small, engine, samples)
    before = resident_mb()
    scene = build(960, 540, levels=levels)
    for _ in range(3):
        f12_ms(scene, engine, samples)
    return {"engine": engine, "added_mb": resident_mb() - before, "levels": levels,
            "triangles": SUZANNE_TRIANGLES * 4 ** levels + 2 * 64 * 31 + 2}


def resident_mb() -> float:
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmRSS:")) / 1024.0


def memory(triangles: int) -> list[dict]:
    rows = []
    for engine in ("SHADERDEMO", "BLENDER_WORKBENCH", compat.EEVEE_ENGINE):
        done = subprocess.run([sys.executable, str(REPO / "benchmarks" / "bench_peers.py"), "--memory-child", engine,
                               "--triangles", str(triangles)], capture_output=True, text=True, check=True)
        rows.append(json.loads(done.stdout.strip().splitlines()[-1]))
        print(f"  {engine:18} +{rows[-1]['added_mb']:.0f} MB (~{rows[-1]['triangles']:,} triangles; {load()})", flush=True)
    return rows
