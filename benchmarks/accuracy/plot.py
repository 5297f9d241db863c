"""A small scatter plot rasterised with numpy and labelled with Blender's font (no extra packages)."""

from __future__ import annotations

import math

import numpy as np

WHITE, BLACK, GREY = (1.0, 1.0, 1.0), (0.1, 0.1, 0.1), (0.8, 0.8, 0.8)
PALETTE = [(0.12, 0.47, 0.71), (1.0, 0.5, 0.05), (0.17, 0.63, 0.17), (0.84, 0.15, 0.16), (0.58, 0.4, 0.74),
           (0.55, 0.34, 0.29)]


def _stamp_text(canvas, text_mask, text, x, y, color=BLACK, size=13, anchor="left"):
    """Draw `text` with its baseline box's left (or right/centre) edge at pixel (x, y)."""
    width = int(len(text) * size * 0.62) + 12
    height = size + 10
    mask = text_mask(text, width, height, size)
    used = np.nonzero(mask.max(axis=0) > 0.05)[0]
    if len(used) == 0:
        return
    mask = mask[:, : used[-1] + 2]
    if anchor == "right":
        x -= mask.shape[1]
    elif anchor == "centre":
        x -= mask.shape[1] // 2
    y -= height // 2
    h, w = canvas.shape[:2]
    x0, y0, x1, y1 = max(x, 0), max(y, 0), min(x + mask.shape[1], w), min(y + mask.shape[0], h)
    if x1 <= x0 or y1 <= y0:
        return
    m = mask[y0 - y:y1 - y, x0 - x:x1 - x, None]
    canvas[y0:y1, x0:x1] = canvas[y0:y1, x0:x1] * (1 - m) + np.array(color) * m


def _disc(canvas, x, y, radius, color, square=False):
    """A filled circle (or square) of `radius` pixels centred on (x, y)."""
    h, w = canvas.shape[:2]
    y0, y1 = max(int(y - radius), 0), min(int(y + radius) + 1, h)
    x0, x1 = max(int(x - radius), 0), min(int(x + radius) + 1, w)
    if y1 <= y0 or x1 <= x0:
        return
    ys, xs = np.mgrid[y0:y1, x0:x1]
    if square:
        inside = (np.abs(xs - x) <= radius) & (np.abs(ys - y) <= radius)
    else:
        inside = (xs - x) ** 2 + (ys - y) ** 2 <= radius**2
    canvas[y0:y1, x0:x1][inside] = color


def scatter(points, x_label, y_label, title, text_mask, size=(1100, 700), log_x=True, log_y=True, legend=()):
    """points: dicts with x, y, label, color (rgb), square (bool). Returns an (H, W, 3) display-referred image."""
    width, height = size
    left, right, top, bottom = 90, 260, 50, 70
    canvas = np.ones((height, width, 3))
    xs = np.array([p["x"] for p in points], dtype=np.float64)
    ys = np.array([p["y"] for p in points], dtype=np.float64)
    fx = (lambda v: np.log10(v)) if log_x else (lambda v: v)
    fy = (lambda v: np.log10(v)) if log_y else (lambda v: v)
    x_lo, x_hi = fx(xs.min()), fx(xs.max())
    y_lo, y_hi = fy(ys.min()), fy(ys.max())
    pad_x, pad_y = max((x_hi - x_lo) * 0.08, 0.05), max((y_hi - y_lo) * 0.08, 0.05)
    x_lo, x_hi, y_lo, y_hi = x_lo - pad_x, x_hi + pad_x, y_lo - pad_y, y_hi + pad_y
    plot_w, plot_h = width - left - right, height - top - bottom

    def to_px(vx, vy):
        return (left + (fx(vx) - x_lo) / (x_hi - x_lo) * plot_w, top + (1 - (fy(vy) - y_lo) / (y_hi - y_lo)) * plot_h)

    for lo, hi, log, horizontal in ((x_lo, x_hi, log_x, False), (y_lo, y_hi, log_y, True)):
        ticks = _ticks(lo, hi, log)
        for value, label in ticks:
            if horizontal:
                _, py = to_px(xs.min(), value)
                canvas[int(py), left:left + plot_w] = GREY
                _stamp_text(canvas, text_mask, label, left - 8, int(py), anchor="right", size=12)
            else:
                px, _ = to_px(value, ys.min())
                canvas[top:top + plot_h, int(px)] = GREY
                _stamp_text(canvas, text_mask, label, int(px), top + plot_h + 16, anchor="centre", size=12)
    canvas[top:top + plot_h, left] = BLACK
    canvas[top + plot_h, left:left + plot_w] = BLACK
    for p in points:
        px, py = to_px(p["x"], p["y"])
        _disc(canvas, px, py, 5, p["color"], p.get("square", False))
        if p.get("label"):
            _stamp_text(canvas, text_mask, p["label"], int(px) + 8, int(py), color=p["color"], size=11)
    _stamp_text(canvas, text_mask, title, width // 2, 22, size=16, anchor="centre")
    _stamp_text(canvas, text_mask, x_label, left + plot_w // 2, height - 22, size=13, anchor="centre")
    _stamp_text(canvas, text_mask, y_label, 8, top - 22, size=13)
    for index, (text, color, square) in enumerate(legend):
        y = top + 10 + index * 22
        _disc(canvas, width - right + 30, y, 5, color, square)
        _stamp_text(canvas, text_mask, text, width - right + 42, y, size=12)
    return canvas


def _ticks(lo: float, hi: float, log: bool) -> list[tuple[float, str]]:
    if log:
        ticks = []
        for exponent in range(math.floor(lo), math.ceil(hi) + 1):
            for mantissa in (1, 2, 5):
                value = mantissa * 10.0**exponent
                if lo <= math.log10(value) <= hi:
                    ticks.append((value, f"{value:g}"))
        return ticks
    step = 10 ** math.floor(math.log10(max(hi - lo, 1e-12))) / 2
    start = math.ceil(lo / step) * step
    return [(v, f"{v:g}") for v in np.arange(start, hi, step)]


def display_to_linear(rgb: np.ndarray) -> np.ndarray:
    """Inverse sRGB: so that saving through the Standard view transform gives these display colours."""
    rgb = np.clip(rgb, 0.0, 1.0)
    return np.where(rgb <= 0.04045, rgb / 12.92, ((rgb + 0.055) / 1.055) ** 2.4)
