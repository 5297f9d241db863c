"""Anti-aliasing: edge error and F12 time of 1-64 render samples and of the post-process FXAA, on
every demo scene and a user-like scene (bench_samples.py's: a subdivided Suzanne with cel shading
and a hull outline on a floor, three suns one shadowed, a spot).

Per scene, at 320x180 (quick: 160x90, 1 and 8 samples): the reference is 256 samples (32 quick), every pixel
shaded in every sample (render/sparse_samples.py off); 8 samples are measured both ways, later samples
shading only what changes (the default) and every pixel; edge pixels are
where it changes by more than 0.05 within 3x3. Each configuration's edge error is the RMSE of RGB
on those pixels against the reference, and against a 1-sample render at 8x the resolution
box-filtered down (coverage; the blur demo's sigma is in pixels, so there the second is not a like
comparison). Time: render_image (the F12 pipeline) of that configuration, one warm frame. The
runner writes OUT/antialiasing.md, OUT/antialiasing.json and OUT/antialiasing_accuracy.png.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.blender import demos
from shaderdemo_addon.render import sparse_samples

from .common import markdown_table
from .plot import PALETTE, scatter

NAME = "antialiasing"
PLOT = "antialiasing_accuracy.png"
SAMPLES = (1, 2, 4, 8, 16, 32, 64)
FINE = 8  # the coverage render's resolution factor


sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from bench_samples import build_scene, edge_pixels  # noqa: E402  (the user-like scene and the edge pixels of its curve)


def _render(scene, width: int, height: int, samples: int, post_aa: bool = False,
            every_pixel: bool = False) -> tuple[np.ndarray, float]:
    props = scene.shaderdemo
    props.sampling.render_samples, props.post_aa.enabled = samples, post_aa
    sparse_samples.ENABLED = not every_pixel
    try:
        start = time.perf_counter()
        image = sd.render_image(scene, width, height)
        return image, (time.perf_counter() - start) * 1000.0
    finally:
        sparse_samples.ENABLED = True


def box_down(image: np.ndarray, factor: int) -> np.ndarray:
    h, w = image.shape[0] // factor, image.shape[1] // factor
    return image.reshape(h, factor, w, factor, -1).mean(axis=(1, 3))


def rmse(a: np.ndarray, b: np.ndarray, mask: np.ndarray) -> float:
    return float(np.sqrt(np.mean((a[mask][:, :3] - b[mask][:, :3]) ** 2))) if mask.any() else 0.0


def measure(name: str, scene, width: int, height: int, reference_samples: int, counts=SAMPLES) -> list[dict]:
    reference, _ = _render(scene, width, height, reference_samples, every_pixel=True)
    coverage = box_down(_render(scene, width * FINE, height * FINE, 1)[0], FINE)
    edges = edge_pixels(reference)
    _render(scene, width, height, 1)  # warm: shaders, meshes, maps
    configurations = [(f"{n} sample{'s' if n > 1 else ''}", n, False, False) for n in counts]
    configurations += [("8 samples, every pixel shaded", 8, False, True), ("FXAA (1 sample)", 1, True, False)]
    rows = []
    for label, samples, post_aa, every_pixel in configurations:
        image, ms = _render(scene, width, height, samples, post_aa, every_pixel)
        rows.append({"scene": name, "configuration": label, "samples": samples, "post_aa": post_aa,
                     "every_pixel": every_pixel,
                     "edge_rmse": rmse(image, reference, edges), "coverage_rmse": rmse(image, coverage, edges),
                     "ms": ms, "edge_pixels": int(edges.sum())})
        print(f"  {name:20} {label:16} edge RMSE {rows[-1]['edge_rmse']:.4f} (coverage "
              f"{rows[-1]['coverage_rmse']:.4f}) {ms:8.1f} ms", flush=True)
    one = rows[0]
    for row in rows:
        row["relative"] = row["edge_rmse"] / one["edge_rmse"] if one["edge_rmse"] > 0 else 0.0
    return rows


def run(args, out: Path) -> dict:
    width, height = (160, 90) if args.quick else (320, 180)
    reference_samples, counts = (32, (1, 8)) if args.quick else (256, SAMPLES)
    rows = []
    scenes = [(demos.slug(demo_id), demos.demo_scene(demo_id)) for demo_id in demos.DEMOS]
    scenes.append(("user_suzanne", build_scene(width, height)))
    for name, scene in scenes:
        rows += measure(name, scene, width, height, reference_samples, counts)
    return {"size": [width, height], "reference_samples": reference_samples, "gpu": gpu.platform.renderer_get(),
            "rows": rows}


def markdown(summary: dict) -> str:
    width, height = summary["size"]
    lines = [f"### Anti-aliasing: {width}x{height}, {summary['gpu']}", "",
             f"*edge RMSE*: RGB on the pixels where {summary['reference_samples']} samples (every pixel shaded in "
             "every sample) change by more than "
             "0.05 within 3x3, against those samples; *of 1 sample's*: the same relative to one sample; "
             f"*coverage RMSE*: against a 1-sample render at {FINE}x the resolution box-filtered down "
             "(anti-aliasing converges to coverage, not to a blur; not a like comparison for the blur demo, "
             "whose sigma is in pixels); *ms*: render_image (the F12 pipeline), one warm frame.", ""]
    lines += markdown_table(("scene", "configuration", "edge RMSE", "of 1 sample's", "coverage RMSE", "ms"),
                            [(r["scene"], r["configuration"], f"{r['edge_rmse']:.4f}", f"{r['relative']:.2f}",
                              f"{r['coverage_rmse']:.4f}", f"{r['ms']:.0f}") for r in summary["rows"]])
    eight = [r["relative"] for r in summary["rows"] if r["samples"] == 8 and not r["post_aa"] and not r["every_pixel"]]
    fxaa = [r["relative"] for r in summary["rows"] if r["post_aa"]]
    if eight:
        lines += ["", f"8 samples: {min(eight):.2f}-{max(eight):.2f} of one sample's edge error over the scenes "
                      f"(median {float(np.median(eight)):.2f}); FXAA: {min(fxaa):.2f}-{max(fxaa):.2f} "
                      f"(median {float(np.median(fxaa)):.2f})."]
        by = {(r["scene"], r["configuration"]): r for r in summary["rows"]}
        pairs = [(by[(s, "8 samples")], r) for (s, c), r in by.items() if c == "8 samples, every pixel shaded"]
        lines += ["", "8 samples shading only what changes against every pixel: edge RMSE "
                      + ", ".join(f"{s['scene']} {s['edge_rmse']:.4f}/{f['edge_rmse']:.4f} "
                                  f"({s['ms']:.0f}/{f['ms']:.0f} ms)" for s, f in pairs) + "."]
    return "\n".join(lines) + "\n"


def plot(summary: dict) -> np.ndarray:
    names = list(dict.fromkeys(r["scene"] for r in summary["rows"]))
    colors = {name: PALETTE[i % len(PALETTE)] for i, name in enumerate(names)}
    points = [{"x": max(r["ms"], 1e-2), "y": max(r["relative"], 1e-3), "color": colors[r["scene"]],
               "square": r["post_aa"], "label": "FXAA" if r["post_aa"] else f"{r['samples']}{' every' if r.get('every_pixel') else ''}"}
              for r in summary["rows"]]
    legend = [(name, colors[name], False) for name in names] + [("square: FXAA; label: samples", (0.3, 0.3, 0.3), True)]
    return scatter(points, "render_image ms", "edge RMSE / one sample's", "Anti-aliasing: edge error against time",
                   sd.image_io.text_mask, legend=legend)
