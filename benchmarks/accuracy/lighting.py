"""Lighting precision: float16 and float32 colour targets against the float64 reference of the
lighting equation, on a sphere under an orthographic camera (every pixel's normal known analytically)."""

from __future__ import annotations

import statistics

import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd

from .common import default_mark, icosphere, markdown_table, top_camera

NAME = "lighting"
PLOT = None


def run(args, out) -> dict:
    from mathutils import Vector

    from shaderdemo_addon.effects.lit import shade_reference
    from shaderdemo_addon.scene.lights import SunLight

    size = 96 if args.quick else 512
    scene = bpy.data.scenes.new("accuracy_lighting")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"  # the reference below: colour x strength suns, 0.2 ambient
    scene.shaderdemo.use_background_override = True
    mesh = icosphere(6)
    ball = bpy.data.objects.new("accuracy_ball", mesh)
    scene.collection.objects.link(ball)
    top_camera(scene, "accuracy_light_camera", 2.4, 10.0)
    suns = []
    for index, (color, direction, strength) in enumerate((((1.0, 0.3, 0.2), (1.0, 0.4, 0.8), 0.9),
                                                          ((0.2, 0.5, 1.0), (-0.7, 0.3, 0.6), 0.7))):
        light = bpy.data.lights.new(f"accuracy_sun_{index}", "SUN")
        light.color, light.energy, light.use_shadow = color, strength, False
        ob = bpy.data.objects.new(f"accuracy_sun_{index}", light)
        d = np.array(direction) / np.linalg.norm(direction)
        ob.rotation_euler = Vector(d).to_track_quat("Z", "Y").to_euler()
        scene.collection.objects.link(ob)
        suns.append(SunLight(ob.name, d, np.array(color) * strength))
    centres = (np.arange(size) + 0.5) / size * 2.4 - 1.2
    x, y = np.meshgrid(centres, -centres)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1 - r2, 0, None))], axis=-1)
    reference = shade_reference(normals, np.array([0.8, 0.8, 0.8]), suns, [0.2] * 3)
    inside = r2 < 0.9**2
    rows = []
    for fmt in ("RGBA16F", "RGBA32F"):
        scene.shaderdemo.target_format = fmt
        sd.render_image(scene, size, size)
        times = [(sd.render_image(scene, size, size), sd.last_frame_stats()["total_ms"]) for _ in range(3)]
        image = times[-1][0]
        error = np.abs(image[..., :3].astype(np.float64) - reference)[inside]
        rows.append({"format": fmt, "frame_ms": statistics.median(t[1] for t in times), "max_error": float(error.max()),
                     "mean_error": float(error.mean()), "default": fmt == "RGBA32F"})
        print(f"  lighting {fmt}: max error {error.max():.2e}, mean {error.mean():.2e}", flush=True)
    return {"size": size, "rows": rows, "gpu": gpu.platform.renderer_get()}


def markdown(summary: dict) -> str:
    size = summary["size"]
    lines = [f"### Lighting precision: {size}x{size} sphere (icosphere of subdivision 6) under two suns, "
             "against the float64 reference", ""]
    lines += markdown_table(("target", "frame ms", "max error", "mean error"),
                            [(f"{r['format']}{default_mark(r)}", f"{r['frame_ms']:.1f}", f"{r['max_error']:.2e}",
                              f"{r['mean_error']:.2e}") for r in summary["rows"]])
    lines.append("\nThe remaining error of RGBA32F is the faceted sphere's interpolated normals; RGBA16F adds "
                 "its 11-bit mantissa (about 5e-4 near 1).\n")
    return "\n".join(lines)
