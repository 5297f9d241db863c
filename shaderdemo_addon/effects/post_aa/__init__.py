"""Post-process anti-aliasing: FXAA 3.11, quality variant (Timothy Lottes' algorithm), one
full-screen pass on the frame's colour at one sample per pixel.

It runs after the scene's passes, the screen-space outline and the wireframe (so their stair
steps are smoothed too) and before the blur and the light widgets: the blur of an aliased frame
keeps its steps wherever its mix is below 1, and FXAA over an already blurred image finds no
edges; widgets are one-pixel overlay lines, which FXAA would break into dashes (games run it
before their HUD for the same reason). GLSL: post_aa_frag.glsl, glsl/fullscreen_vert.glsl.

Premultiplied alpha: the output is the source's texel (flat regions, exactly) or one bilinear
fetch of it, a convex mix of premultiplied texels, so alpha stays premultiplied and in [0, 1]; the
luma it detects edges with sees the colour over mid grey, so silhouettes against a transparent
film are found by their alpha. `fxaa_reference` is the same algorithm in float64 numpy.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...draw.frame_graph import FrameContext, RenderPass, TargetSpec
from ...draw.fullscreen import draw_fullscreen, fullscreen_shader_info

OUTPUT = "post_aa_output"


@dataclass(frozen=True)
class Preset:
    """One quality preset: FXAA 3.11's search steps (texels) and thresholds."""

    steps: tuple  # FXAA_QUALITY__P0.. of the preset named in the comment
    edge_threshold: float  # minimum local contrast relative to the brightest neighbour
    edge_threshold_min: float  # minimum local contrast (dark regions)
    subpix: float  # sub-pixel aliasing removal, 0..1


PRESETS = {
    "LOW": Preset((1.0, 1.5, 2.0, 4.0, 12.0), 0.250, 0.0833, 0.50),  # FXAA_QUALITY__PRESET 12
    "MEDIUM": Preset((1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0), 0.166, 0.0833, 0.75),  # 29
    "HIGH": Preset((1.0, 1.0, 1.0, 1.0, 1.0, 1.5, 2.0, 2.0, 2.0, 2.0, 4.0, 8.0), 0.125, 0.0625, 0.75),  # 39
}


def shader_name(quality: str) -> str:
    return f"post_aa_{quality.lower()}"


def _fxaa_info(preset: Preset):
    defines = (("STEP_COUNT", str(len(preset.steps))), ("STEP_LIST", ", ".join(f"{s:.1f}" for s in preset.steps)),
               ("EDGE_THRESHOLD", f"{preset.edge_threshold:.4f}"),
               ("EDGE_THRESHOLD_MIN", f"{preset.edge_threshold_min:.4f}"), ("SUBPIX", f"{preset.subpix:.4f}"))
    return fullscreen_shader_info("post_aa_frag.glsl", ("source",), defines=defines)


SHADERS = {shader_name(q): (lambda p=p: _fxaa_info(p)) for q, p in PRESETS.items()}
SHADERS["post_aa_copy"] = lambda: fullscreen_shader_info("post_aa_frag.glsl", ("source",), defines=(
    "COPY_ONLY", ("STEP_COUNT", "1"), ("STEP_LIST", "1.0")))


@dataclass(frozen=True)
class PostAAValues:
    """The post AA's frame values (snapshot.values.post_aa), None when it is off."""

    quality: str  # a PRESETS key


def frame_values(record) -> PostAAValues | None:
    return PostAAValues(str(record.quality)) if record.enabled else None


def passes(snapshot, plan, graph) -> list[RenderPass]:
    values = snapshot.values.post_aa
    if values is None:
        return []
    frame = graph.color_input()
    graph.declare(OUTPUT, TargetSpec(snapshot.values.target_format, 1.0, clear=False))
    graph.push_color(OUTPUT)
    return [RenderPass("post_aa_copy", lambda ctx: _draw(ctx, frame, "post_aa_copy"), writes=(OUTPUT,), reads=(frame,)),
            RenderPass("post_aa", lambda ctx: _draw(ctx, frame, shader_name(values.quality)), writes=(OUTPUT,),
                       reads=(frame,))]


def _draw(ctx: FrameContext, frame: str, shader: str) -> None:
    """The copy, then the edges over it (the rest of the FXAA pass is discarded)."""
    def bind(program):
        program.uniform_sampler("source", ctx.textures[frame])

    draw_fullscreen(ctx, shader, OUTPUT, bind)


# --- float64 reference (post_aa_frag.glsl line by line, vectorised over the pixels) ---

def luma(rgba: np.ndarray) -> np.ndarray:
    y = rgba[..., :3] @ np.array([0.299, 0.587, 0.114]) + 0.5 * (1.0 - rgba[..., 3])
    return np.sqrt(np.clip(y, 0.0, 1.0))


def bilinear(image: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Clamp-to-edge bilinear fetch at texel-space points (texel centres at i + 0.5)."""
    height, width = image.shape[:2]
    x, y = x - 0.5, y - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = (x - x0)[:, None], (y - y0)[:, None]
    xi = [np.clip(x0.astype(int) + d, 0, width - 1) for d in (0, 1)]
    yi = [np.clip(y0.astype(int) + d, 0, height - 1) for d in (0, 1)]
    top = image[yi[0], xi[0]] * (1 - fx) + image[yi[0], xi[1]] * fx
    bottom = image[yi[1], xi[0]] * (1 - fx) + image[yi[1], xi[1]] * fx
    return top * (1 - fy) + bottom * fy


def fxaa_reference(image: np.ndarray, quality: str = "MEDIUM") -> tuple[np.ndarray, np.ndarray]:
    """FXAA of an (H, W, 4) premultiplied image in GPU row order (row 0 at the bottom), float64.
    Returns (result, edge mask: the pixels that did not exit early)."""
    preset = PRESETS[quality]
    image = np.asarray(image, dtype=np.float64)
    height, width = image.shape[:2]
    lum = np.pad(luma(image), 1, mode="edge")

    def at(dx, dy):
        return lum[1 + dy:1 + dy + height, 1 + dx:1 + dx + width]

    m, s, e, n, w = at(0, 0), at(0, -1), at(1, 0), at(0, 1), at(-1, 0)
    range_max = np.maximum.reduce([m, s, e, n, w])
    range_min = np.minimum.reduce([m, s, e, n, w])
    edge = (range_max - range_min) >= np.maximum(preset.edge_threshold_min, range_max * preset.edge_threshold)
    result = image.copy()
    ys, xs = np.nonzero(edge)
    if len(ys) == 0:
        return result, edge
    m, s, e, n, w = (a[ys, xs] for a in (m, s, e, n, w))
    nw, se, ne, sw = (at(dx, dy)[ys, xs] for dx, dy in ((-1, 1), (1, -1), (1, 1), (-1, -1)))
    rng = np.maximum.reduce([m, s, e, n, w]) - np.minimum.reduce([m, s, e, n, w])
    edge_horz = np.abs(nw + sw - 2 * w) + 2 * np.abs(n + s - 2 * m) + np.abs(ne + se - 2 * e)
    edge_vert = np.abs(sw + se - 2 * s) + 2 * np.abs(w + e - 2 * m) + np.abs(nw + ne - 2 * n)
    horz = edge_horz >= edge_vert
    subpix_a = 2 * (n + s + w + e) + (nw + sw + ne + se)
    subpix_c = np.clip(np.abs(subpix_a / 12 - m) / rng, 0, 1)
    subpix_h = ((-2 * subpix_c + 3) * subpix_c ** 2) ** 2 * preset.subpix
    neg, pos = np.where(horz, s, w), np.where(horz, n, e)
    pair_neg = np.abs(neg - m) >= np.abs(pos - m)
    gradient_scaled = 0.25 * np.maximum(np.abs(neg - m), np.abs(pos - m))
    length_sign = np.where(pair_neg, -1.0, 1.0)
    luma_pair = 0.5 * (m + np.where(pair_neg, neg, pos))

    px, py = xs + 0.5, ys + 0.5
    bx, by = px + np.where(horz, 0.0, 0.5 * length_sign), py + np.where(horz, 0.5 * length_sign, 0.0)
    sx, sy = np.where(horz, 1.0, 0.0), np.where(horz, 0.0, 1.0)
    steps = preset.steps
    nx, ny = bx - sx * steps[0], by - sy * steps[0]
    qx, qy = bx + sx * steps[0], by + sy * steps[0]
    end_n = luma(bilinear(image, nx, ny)) - luma_pair
    end_p = luma(bilinear(image, qx, qy)) - luma_pair
    done_n, done_p = np.abs(end_n) >= gradient_scaled, np.abs(end_p) >= gradient_scaled
    for i in range(1, len(steps)):
        move_n, move_p = ~done_n, ~done_p
        nx, ny = nx - np.where(move_n, sx * steps[i], 0), ny - np.where(move_n, sy * steps[i], 0)
        qx, qy = qx + np.where(move_p, sx * steps[i], 0), qy + np.where(move_p, sy * steps[i], 0)
        if i == len(steps) - 1:
            break
        end_n = np.where(move_n, luma(bilinear(image, nx, ny)) - luma_pair, end_n)
        end_p = np.where(move_p, luma(bilinear(image, qx, qy)) - luma_pair, end_p)
        done_n, done_p = np.abs(end_n) >= gradient_scaled, np.abs(end_p) >= gradient_scaled

    dst_n, dst_p = np.where(horz, px - nx, py - ny), np.where(horz, qx - px, qy - py)
    below = m - luma_pair < 0
    good = np.where(dst_n < dst_p, (end_n < 0) != below, (end_p < 0) != below)
    pixel_offset = np.where(good, 0.5 - np.minimum(dst_n, dst_p) / (dst_n + dst_p), 0.0)
    offset = np.maximum(pixel_offset, subpix_h) * length_sign
    fx, fy = px + np.where(horz, 0.0, offset), py + np.where(horz, offset, 0.0)
    result[ys, xs] = bilinear(image, fx, fy)
    return result, edge
