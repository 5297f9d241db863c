"""Shadows: every map resolution x filter x bias setting on a floor with a resting cube.

Per setting: ms per frame, the share of floor pixels misclassified against BVH ray casts towards
the sun, acne (false shadow on a floor lit at 80 degrees) and peter-panning (lit gap at the
cube's foot, in pixels). The runner writes OUT/shadows.md, OUT/shadows.json and
OUT/shadows_accuracy.png.
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.blender.render_api import evaluated_depsgraph
from shaderdemo_addon.render.renderer import get_renderer

from .common import markdown_table, top_camera
from .plot import PALETTE, scatter

NAME = "shadows"
PLOT = "shadows_accuracy.png"

def shadow_scene(size: int, zenith_degrees: float, with_cube: bool):
    """Floor (white, 12 x 12) seen from above by an orthographic camera; a unit cube resting on it."""
    import bmesh

    scene = bpy.data.scenes.new(f"accuracy_shadow_{zenith_degrees}_{with_cube}")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"  # the 0.2 ambient the thresholds below assume
    mesh = bpy.data.meshes.new("accuracy_floor")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=6.0)
    bm.to_mesh(mesh)
    bm.free()
    scene.collection.objects.link(bpy.data.objects.new("accuracy_floor", mesh))
    box = None
    if with_cube:
        cube_mesh = bpy.data.meshes.new("accuracy_cube")
        bm = bmesh.new()
        bmesh.ops.create_cube(bm, size=1.0)
        bm.to_mesh(cube_mesh)
        bm.free()
        box = bpy.data.objects.new("accuracy_cube", cube_mesh)
        box.location = (0.0, 0.0, 0.5)
        scene.collection.objects.link(box)
    top_camera(scene, "accuracy_shadow_camera", 8.0, 20.0)
    light = bpy.data.lights.new("accuracy_sun", "SUN")
    light.energy, light.use_shadow = 0.8, True
    sun_ob = bpy.data.objects.new("accuracy_sun", light)
    angle = math.radians(zenith_degrees)
    from mathutils import Vector

    sun_ob.rotation_euler = Vector((math.sin(angle) * 0.8, math.sin(angle) * 0.6, math.cos(angle))).to_track_quat(
        "Z", "Y").to_euler()
    scene.collection.objects.link(sun_ob)
    return scene, box, sun_ob


def ray_cast_truth(scene, box, sun_ob, size: int, scale: float):
    """(shadowed, floor) masks from BVH ray casts: floor pixels whose ray towards the sun hits the cube."""
    from mathutils import Vector
    from mathutils.bvhtree import BVHTree

    depsgraph = evaluated_depsgraph(scene)  # evaluated transforms of this (inactive) scene
    box, sun_ob = box.evaluated_get(depsgraph), sun_ob.evaluated_get(depsgraph)
    world = box.matrix_world
    tree = BVHTree.FromPolygons([world @ v.co for v in box.data.vertices], [p.vertices[:] for p in box.data.polygons])
    to_light = (sun_ob.matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0))).normalized()
    centres = (np.arange(size) + 0.5) / size * scale - scale / 2
    shadowed = np.zeros((size, size), bool)
    floor = np.zeros((size, size), bool)
    down = Vector((0.0, 0.0, -1.0))
    for row in range(size):
        y = -centres[row]
        for col in range(size):
            x = centres[col]
            if tree.ray_cast(Vector((x, y, 10.0)), down)[0] is not None:
                continue
            floor[row, col] = True
            shadowed[row, col] = tree.ray_cast(Vector((x, y, 1e-4)), to_light)[0] is not None
    return shadowed, floor


BIAS_SETTINGS = {"none": (0.0, 0.0, 0.0), "default": (1.0, 1.5, 1.0), "high": (4.0, 6.0, 4.0)}


def run(args, out: Path) -> dict:
    size, scale, repeats = (48 if args.quick else 256), 8.0, max(3, args.frames // 2)
    scene, box, sun_ob = shadow_scene(size, 45.0, True)
    print("shadows: ray-casting the truth ...", flush=True)
    truth, floor = ray_cast_truth(scene, box, sun_ob, size, scale)
    sun_ob.data.use_shadow = False
    unshadowed = sd.render_image(scene, size, size)
    sun_ob.data.use_shadow = True
    acne_scene, _, acne_sun = shadow_scene(size, 80.0, False)
    acne_sun.data.use_shadow = False
    acne_plain = sd.render_image(acne_scene, size, size)
    acne_sun.data.use_shadow = True
    footprint = ~floor
    near_cube = np.zeros_like(footprint)
    for shift in range(1, 4):
        for axis in (0, 1):
            near_cube |= np.roll(footprint, shift, axis) | np.roll(footprint, -shift, axis)
    near_cube &= floor & truth
    rows = []
    resolutions = ("512", "2048") if args.quick else ("512", "1024", "2048", "4096")
    filters = ("PCF3",) if args.quick else ("NONE", "PCF3", "PCF5", "POISSON")
    for resolution in resolutions:
        for filter_mode in filters:
            for bias_name, bias in BIAS_SETTINGS.items():
                for target in (scene, acne_scene):
                    props = target.shaderdemo
                    props.shadows.resolution, props.shadows.filter = resolution, filter_mode
                    props.shadows.bias_constant, props.shadows.bias_slope, props.shadows.normal_offset = bias
                sd.render_image(scene, size, size)  # renders the map
                times = []
                for _ in range(repeats):  # the map is re-used: the cost of shading with it
                    image = sd.render_image(scene, size, size)
                    times.append(sd.last_frame_stats()["total_ms"])
                get_renderer().effect_caches["shadows"].clear()  # force the depth pass once more: its cost
                sd.render_image(scene, size, size)
                depth_ms = sum(ms for name, ms in sd.last_frame_stats()["ms"].items() if name.startswith("shadow_"))
                measured = (unshadowed[..., 0] - image[..., 0] > 0.05) & floor
                acne_image = sd.render_image(acne_scene, size, size)
                rows.append({
                    "resolution": int(resolution), "filter": filter_mode, "bias": bias_name,
                    "frame_ms": statistics.median(times), "depth_pass_ms": depth_ms,
                    "misclassified": float((measured != truth)[floor].mean()),
                    "iou": float((measured & truth).sum() / max((measured | truth).sum(), 1)),
                    "acne_pixels": int((acne_plain[..., 0] - acne_image[..., 0] > 0.05).sum()),
                    "peter_panning_pixels": float((near_cube & ~measured).sum() / max(near_cube.sum(), 1) * 3.0),
                })
                r = rows[-1]
                print(f"  {resolution:>4} {filter_mode:7} bias {bias_name:7}: {r['frame_ms']:6.1f} ms  "
                      f"misclassified {r['misclassified']:.4f}  acne {r['acne_pixels']:5}  "
                      f"peter-panning {r['peter_panning_pixels']:.2f} px", flush=True)
    summary = {"size": [size, size], "gpu": gpu.platform.renderer_get(), "rows": rows,
               "scene": "12 x 12 floor, unit cube resting on it, sun 45 degrees from the zenith (acne: 80 degrees, "
                        "floor only), orthographic camera from above"}
    return summary


def markdown(summary: dict) -> str:
    lines = [f"### Shadows: {summary['scene']}; {summary['size'][0]}x{summary['size'][1]}, {summary['gpu']}", ""]
    lines += markdown_table(
        ("map", "filter", "bias", "frame ms", "depth pass ms", "misclassified", "IoU", "acne px (80°)",
         "peter-panning px"),
        [(r["resolution"], r["filter"], r["bias"], f"{r['frame_ms']:.1f}", f"{r['depth_pass_ms']:.1f}",
          f"{r['misclassified']:.4f}", f"{r['iou']:.3f}", r["acne_pixels"], f"{r['peter_panning_pixels']:.2f}")
         for r in summary["rows"]])
    return "\n".join(lines) + "\n"


def plot(summary: dict) -> np.ndarray:
    colors = {"NONE": PALETTE[0], "PCF3": PALETTE[1], "PCF5": PALETTE[2], "POISSON": PALETTE[3]}
    points = [{"x": r["frame_ms"], "y": max(r["misclassified"], 1e-5), "color": colors[r["filter"]],
               "square": r["bias"] != "default", "label": str(r["resolution"]) + ("*" if r["bias"] == "default"
                                                                                  and r["filter"] == "PCF3"
                                                                                  and r["resolution"] == 2048 else "")}
              for r in summary["rows"] if r["bias"] != "none"]
    legend = [(name, color, False) for name, color in colors.items()]
    legend += [("square: high bias", (0.3, 0.3, 0.3), True), ("label: map size, * default", (0.3, 0.3, 0.3), False)]
    return scatter(points, "milliseconds per frame (map re-used)", "share of misclassified floor pixels",
                   "Shadows: error against time (default and high bias)", sd.image_io.text_mask, legend=legend)


