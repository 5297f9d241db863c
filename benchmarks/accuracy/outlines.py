"""Outlines: width error against an exact Euclidean distance transform, and ms per frame, for the
inverted hull (pixel widths) and the screen-space distance field (jump flood) at 1-256 px.

A smooth UV sphere and a flat-shaded Suzanne under an orthographic camera at 960x540 (the
quick configuration: 320x180, fewer widths). The silhouette is the same render without the
outline; shaderdemo_addon.effects.edge_outline.silhouette_distance gives every pixel's exact
distance to it. Per width and method: the pixels outside the silhouette on the wrong side of the
width (outline where distance > width, or none where distance <= width; coverage >= 0.5 counts
as outline), as a share of the pixels within the width (the ring), those more than 1 px from the
width (what the tests bound), the farthest outline pixel's distance less the width, the frame's
median ms and the outline passes' own. The runner writes OUT/outlines.md, OUT/outlines.json and
OUT/outlines_accuracy.png.
"""

from __future__ import annotations

import statistics
from pathlib import Path

import bmesh
import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.blender.demos import add_mesh
from shaderdemo_addon.effects.edge_outline import silhouette_distance

from .common import markdown_table
from .plot import PALETTE, scatter

NAME = "outlines"
PLOT = "outlines_accuracy.png"
WIDTHS = (1, 2, 4, 8, 16, 32, 64, 128, 256)
METHODS = {"HULL": ("outline_hulls",), "SCREEN": ("outline_flood", "outline_edges")}
MAGENTA, BLUE = (1.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)


SUBJECTS = {
    "sphere": (lambda bm: bmesh.ops.create_uvsphere(bm, u_segments=64, v_segments=32, radius=0.5), True, (0, 0, 0)),
    "suzanne": (lambda bm: bmesh.ops.create_monkey(bm), False, (0.3, 0.2, 0.1)),
}


def _scene(subject: str):
    scene = bpy.data.scenes.new(f"accuracy_outlines_{subject}")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"
    scene.shaderdemo.use_background_override, scene.shaderdemo.background_color = True, BLUE
    camera_data = bpy.data.cameras.new("accuracy_outlines_camera")
    camera_data.type, camera_data.ortho_scale = "ORTHO", 8.0  # 120 px per unit at 960 wide: room for 256 px
    camera = bpy.data.objects.new("accuracy_outlines_camera", camera_data)
    camera.location = (0.0, 0.0, 10.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    build, smooth, rotation = SUBJECTS[subject]
    ob = add_mesh(scene, f"accuracy_outlines_{subject}", build, (1.0, 1.0, 1.0, 1.0), smooth)
    ob.rotation_euler = rotation
    ob.shaderdemo.outline.color = MAGENTA
    return scene, ob


def run(args, out: Path) -> dict:
    width, height = (320, 180) if args.quick else (960, 540)
    widths = (1, 8, 64) if args.quick else WIDTHS
    repeats = 1 if args.quick else max(3, args.frames // 2)
    rows = []
    for subject in SUBJECTS:
        scene, ob = _scene(subject)
        ob.shaderdemo.outline.enabled = False
        sd.render_image(scene, width, height)
        plain_frames = []
        for _ in range(repeats):
            plain = sd.render_image(scene, width, height)
            plain_frames.append(sd.last_frame_stats()["total_ms"])
        silhouette = ~np.all(np.abs(plain[..., :3] - BLUE[:3]) < 1e-4, axis=-1)
        distance = silhouette_distance(silhouette)
        outside = ~silhouette
        ob.shaderdemo.outline.enabled = True
        for method, passes in METHODS.items():
            ob.shaderdemo.outline.mode, ob.shaderdemo.outline.width_mode = method, "PIXELS"
            for asked in widths:
                ob.shaderdemo.outline.width = float(asked)
                image = sd.render_image(scene, width, height)  # (compiles, uploads)
                frames = []
                for _ in range(repeats):
                    image = sd.render_image(scene, width, height)
                    frames.append(sd.last_frame_stats())
                coverage = image[..., 0]  # magenta over blue: red is the outline's coverage
                outline = outside & (coverage >= 0.5)
                expected = outside & (distance <= asked)
                wrong = outline ^ expected
                sure = np.abs(distance - asked) > 1.0
                row = {"subject": subject, "method": method, "width": asked,
                       "wrong": int(wrong.sum()), "ring": int(expected.sum()),
                       "wrong_share": float(wrong.sum() / max(expected.sum(), 1)),
                       "wrong_beyond_1px": int((wrong & sure).sum()),
                       "overshoot_px": float(distance[outline].max() - asked) if outline.any() else None,
                       "frame_ms": statistics.median(f["total_ms"] for f in frames),
                       "plain_ms": statistics.median(plain_frames),
                       "outline_ms": statistics.median(sum(f["ms"].get(p, 0.0) for p in passes) for f in frames),
                       "outline_best_ms": min(sum(f["ms"].get(p, 0.0) for p in passes) for f in frames),
                       "draw_calls": frames[-1]["draw_calls"]}
                rows.append(row)
                print(f"  {subject:8} {method:6} {asked:4d} px: wrong {row['wrong']:6d} of {row['ring']:7d} "
                      f"({row['wrong_share']:.4f}), beyond 1 px {row['wrong_beyond_1px']:5d}, "
                      f"frame {row['frame_ms']:6.1f} ms, outline {row['outline_ms']:6.1f} ms", flush=True)
        bpy.data.batch_remove(list(scene.objects))
        bpy.data.scenes.remove(scene)
    return {"size": [width, height], "gpu": gpu.platform.renderer_get(), "rows": rows,
            "scene": "a smooth UV sphere (64x32, 60 px radius) and a flat-shaded Suzanne (~120 px), orthographic, "
                     "lit, outline widths in pixels (the hull's Pixels mode, default mitre limit and depth offset)"}


def markdown(summary: dict) -> str:
    lines = [f"### Outlines: {summary['scene']}; {summary['size'][0]}x{summary['size'][1]}, {summary['gpu']}", "",
             "*wrong*: pixels outside the silhouette on the wrong side of the width against the exact Euclidean "
             "distance transform (coverage >= 0.5 is outline), and as a share of the ring (the pixels within the "
             "width); *beyond 1 px*: those whose distance is more than 1 px from the width; *overshoot*: the "
             "farthest outline pixel's distance less the width. Frame ms and the outline passes' ms are medians; "
             "*no outline* is the same frame without it; *best*: the fastest of the timed frames (the machine is "
             "shared, so the median carries other processes' load); *draws*: the frame's draw calls.", ""]
    lines += markdown_table(
        ("subject", "method", "width px", "wrong", "ring", "wrong / ring", "beyond 1 px", "overshoot px",
         "draws", "frame ms", "outline ms", "outline best ms", "no outline ms"),
        [(r["subject"], "hull" if r["method"] == "HULL" else "distance field", r["width"], r["wrong"], r["ring"],
          f"{r['wrong_share']:.4f}", r["wrong_beyond_1px"],
          "-" if r["overshoot_px"] is None else f"{r['overshoot_px']:.2f}", r["draw_calls"], f"{r['frame_ms']:.1f}",
          f"{r['outline_ms']:.1f}", f"{r['outline_best_ms']:.1f}", f"{r['plain_ms']:.1f}") for r in summary["rows"]])
    screen = {(r["subject"], r["width"]): r["outline_best_ms"] for r in summary["rows"] if r["method"] == "SCREEN"}
    ratios = [f"{s}: {screen[(s, 128)] / screen[(s, 8)]:.2f}x" for s in SUBJECTS
              if (s, 128) in screen and (s, 8) in screen and screen[(s, 8)] > 0]
    if ratios:
        lines += ["", f"Distance-field outline passes at 128 px against 8 px (best of the timed frames): "
                      f"{', '.join(ratios)}; by draw count (one seed pass, the flood steps, the composite) 11 / 7 = 1.57x."]
    return "\n".join(lines) + "\n"


def plot(summary: dict) -> np.ndarray:
    colors = {("sphere", "HULL"): PALETTE[0], ("sphere", "SCREEN"): PALETTE[1],
              ("suzanne", "HULL"): PALETTE[2], ("suzanne", "SCREEN"): PALETTE[3]}
    points = [{"x": max(r["outline_ms"], 1e-2), "y": max(r["wrong_share"], 1e-4),
               "color": colors[(r["subject"], r["method"])], "square": r["method"] == "SCREEN",
               "label": f"{r['width']}"} for r in summary["rows"]]
    legend = [(f"{subject} {'hull' if method == 'HULL' else 'distance field'}", color, method == "SCREEN")
              for (subject, method), color in colors.items()]
    legend.append(("label: width px", (0.3, 0.3, 0.3), False))
    return scatter(points, "outline passes, ms per frame", "wrong pixels / ring pixels (exact EDT)",
                   "Outlines: width error against time", sd.image_io.text_mask, legend=legend)
