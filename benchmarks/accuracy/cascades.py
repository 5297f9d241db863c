"""Sun cascades: what camera-fitted cascaded maps buy on floors of growing size.

The teapot on floors of 8, 50 and 200 units under a sun (scripts/shadow_truth.py), for every
cascade count x map resolution and the fit before cascades (one map over every receiver): IoU
of the shadowed floor against BVH ray casts, ms per frame, the depth pass and each cascade's
share; then the shimmer of a camera moved by quarter texels. The runner writes OUT/cascades.md,
OUT/cascades.json and OUT/cascades_accuracy.png.
"""

from __future__ import annotations

import statistics
from pathlib import Path

import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.render.renderer import get_renderer

from .common import markdown_table
from .plot import PALETTE, scatter

NAME = "cascades"
PLOT = "cascades_accuracy.png"

def run(args, out: Path) -> dict:
    from scripts import shadow_truth
    from shaderdemo_addon.effects.shadows import cascades as cascade_fit
    from shaderdemo_addon.effects import shadows

    width, height = (128, 96) if args.quick else (256, 192)
    repeats = 1 if args.quick else max(3, args.frames // 2)
    floors = (200.0,) if args.quick else (8.0, 50.0, 200.0)
    counts = (4,) if args.quick else (1, 2, 3, 4)
    resolutions = ("1024",) if args.quick else ("512", "1024", "2048", "4096")
    rows = []
    for floor_size in floors:
        scene = bpy.data.scenes.new(f"accuracy_cascades_{floor_size:g}")
        scene.render.engine = "SHADERDEMO"
        scene.shaderdemo.light_units = "ORIGINAL"  # sun 0.8 + ambient 0.2: the visibility is read off the floor
        teapot, sun, _camera = shadow_truth.teapot_scene(scene, floor_size, sd)
        fits = [("receivers", 1)] + [("view", count) for count in counts]
        for fit, count in fits:
            for resolution in resolutions:
                shadows.SUN_FIT = "RECEIVERS" if fit == "receivers" else "VIEW"
                scene.shaderdemo.shadows.cascade_count, scene.shaderdemo.shadows.resolution = count, resolution
                try:
                    accuracy = shadow_truth.shadow_iou(scene, teapot, sun, floor_size, width, height, sd)
                    sd.render_image(scene, width, height)  # the maps for this camera
                    frames = []
                    for _ in range(repeats):
                        sd.render_image(scene, width, height)
                        frames.append(sd.last_frame_stats())
                    get_renderer().effect_caches["shadows"].clear()  # the depth pass once more: its cost and its cascades'
                    sd.render_image(scene, width, height)
                    depth = sd.last_frame_stats()
                finally:
                    shadows.SUN_FIT = "VIEW"
                sun_map = depth["shadow_maps"][0]
                row = {"floor": floor_size, "fit": fit, "cascades": count, "resolution": int(resolution),
                       **accuracy, "frame_ms": statistics.median(f["total_ms"] for f in frames),
                       "lit_ms": statistics.median(f["ms"]["lit_objects"] for f in frames),
                       "depth_pass_ms": depth["ms"][f"shadow_depth:{sun.name}"],
                       "cascade_ms": [c["ms"] for c in sun_map["cascades"]],
                       "texel_world": [c["texel_world"] for c in sun_map["cascades"]] or [None],
                       "tile": sun_map["resolution"], "map_bytes": sun_map["size"][0] * sun_map["size"][1] * 4}
                rows.append(row)
                print(f"  floor {floor_size:5g} {fit:9} x{count} {resolution:>4}: IoU {row['iou']:.3f}  "
                      f"false {row['false_shadow']:4}  missed {row['missed_shadow']:4}  frame {row['frame_ms']:6.1f} ms  "
                      f"depth {row['depth_pass_ms']:6.1f} ms", flush=True)
        bpy.data.batch_remove(list(scene.objects))
        bpy.data.scenes.remove(scene)
    shimmer_rows = []
    scene = bpy.data.scenes.new("accuracy_cascades_shimmer")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"
    teapot, sun, _camera = shadow_truth.teapot_scene(scene, 200.0, sd)
    settings = [("defaults", 4, "2048", True), ("coarse: 1 cascade, 512", 1, "512", True),
                ("coarse, not snapped", 1, "512", False)][:1 if args.quick else 3]
    for label, count, resolution, snap in settings:
        scene.shaderdemo.shadows.cascade_count, scene.shaderdemo.shadows.resolution = count, resolution
        cascade_fit.SNAP = snap
        try:
            result = shadow_truth.shimmer(scene, teapot, sun, 200.0, 128, 96, sd,
                                          steps=(1,) if args.quick else (1, 2, 3, 4))
        finally:
            cascade_fit.SNAP = True
        for step in result["steps"]:
            shimmer_rows.append({"setting": label, "texel_world": result["texel_world"], **step})
            print(f"  shimmer {label:24} {step['quarter_texels']}/4 texel: max {step['max_displacement_px']:.0f} px, "
                  f"{step['beyond_one_pixel']} pixels beyond 1 px", flush=True)
    bpy.data.batch_remove(list(scene.objects))
    bpy.data.scenes.remove(scene)
    summary = {"size": [width, height], "gpu": gpu.platform.renderer_get(), "rows": rows, "shimmer": shimmer_rows,
               "scene": "the Utah teapot (height 1.2) on a white floor, sun 53 degrees from the zenith, perspective "
                        "camera 5 units away (clip end 100), defaults otherwise (PCF 3x3, biases 1 / 1.5 / 1)"}
    return summary


def markdown(summary: dict) -> str:
    lines = [f"### Sun cascades: {summary['scene']}; {summary['size'][0]}x{summary['size'][1]}, {summary['gpu']}", "",
             "IoU of the shadowed floor (visibility < 0.5) against BVH ray casts; *receivers* is the fit before "
             "cascades (one map over every receiver). *map* is the Shadow Map setting, the side of the sun's map; "
             "2-4 cascades share it in tiles of half its side. Frame ms with the maps re-used; the depth pass "
             "re-renders every cascade, each timed on its own (the first one's time includes clearing the map).",
             ""]
    lines += markdown_table(
        ("floor", "fit", "cascades", "map", "tile", "IoU", "false shadow px", "missed px", "frame ms", "lit pass ms",
         "depth pass ms", "ms per cascade", "texel (cascade 0)"),
        [(f"{r['floor']:g}", r["fit"], r["cascades"], r["resolution"], r["tile"], f"{r['iou']:.3f}", r["false_shadow"],
          r["missed_shadow"], f"{r['frame_ms']:.1f}", f"{r['lit_ms']:.1f}", f"{r['depth_pass_ms']:.1f}",
          " / ".join(f"{ms:.1f}" for ms in r["cascade_ms"] if ms is not None) or "-",
          f"{r['texel_world'][0]:.4f}" if r["texel_world"][0] else "-") for r in summary["rows"]])
    lines += ["", "Shimmer: the camera moved sideways by quarter texels of cascade 0 (floor 200); the largest "
                  "distance, in pixels, by which a shadow edge moved where the ray-cast truth did not change.", ""]
    lines += markdown_table(
        ("setting", "texel", "moved (texels)", "changed px", "changed in truth", "max edge move px", "px beyond 1"),
        [(r["setting"], f"{r['texel_world']:.4f}", f"{r['quarter_texels']}/4", r["changed_pixels"],
          r["changed_in_truth"], f"{r['max_displacement_px']:.0f}", r["beyond_one_pixel"]) for r in summary["shimmer"]])
    return "\n".join(lines) + "\n"


def plot(summary: dict) -> np.ndarray:
    colors = {"receivers": PALETTE[0], 1: PALETTE[1], 2: PALETTE[2], 3: PALETTE[3],
              4: PALETTE[4 % len(PALETTE)]}
    points = [{"x": r["frame_ms"] + r["depth_pass_ms"], "y": max(1.0 - r["iou"], 1e-4),
               "color": colors["receivers" if r["fit"] == "receivers" else r["cascades"]],
               "square": r["floor"] >= 200, "label": f"{r['floor']:g}:{r['resolution']}"} for r in summary["rows"]]
    legend = [("one map over all receivers", colors["receivers"], False)]
    legend += [(f"{n} cascade{'s' if n > 1 else ''}", colors[n], False) for n in (1, 2, 3, 4)]
    legend += [("square: floor 200", (0.3, 0.3, 0.3), True), ("label: floor:map", (0.3, 0.3, 0.3), False)]
    return scatter(points, "ms per frame with the depth pass", "1 - IoU against ray casts",
                   "Sun shadows: error against time", sd.image_io.text_mask, legend=legend)


