"""Gaussian blur post-process: the original's chain of separate passes.

frame (scene_color) -> blur_downscale (factor 1, 1/2 or 1/4; skipped at 1) -> blur_horizontal
-> blur_vertical -> blur_upscale_composite (bilinear upscale and mix over the frame). The
upscale is done by the composite's bilinear fetch: a separate full-resolution pass would
fill the frame once more for the same pixels. Weights come from the CPU in float64,
normalised to sum to 1. Colours are premultiplied (Blender's convention), so blurring
RGBA gives no dark halos at transparent edges.

GLSL: glsl/blur_downscale_frag.glsl, glsl/blur_pass_frag.glsl, glsl/blur_composite_frag.glsl,
glsl/blur_data.glsl, glsl/fullscreen_vert.glsl, glsl/copy_frag.glsl.
"""

from __future__ import annotations

import math

import numpy as np

from ..frame_graph import SCENE_COLOR, FrameContext, RenderPass, TargetSpec
from ..fullscreen import draw_fullscreen, fullscreen_shader_info
from ..shaders import glsl_define, load_glsl

MAX_BLUR_TAPS = glsl_define("blur_data.glsl", "MAX_BLUR_TAPS")
BLUR_BLOCK = (load_glsl("blur_data.glsl"), "BlurData", "blur")
TAP_CHOICES = (5, 9, 13, 25)
OUTPUT = "blur_output"


SHADERS = {
    "blur_downscale_2": lambda: fullscreen_shader_info("blur_downscale_frag.glsl", ("source",), defines=(("FACTOR", "2"),)),
    "blur_downscale_4": lambda: fullscreen_shader_info("blur_downscale_frag.glsl", ("source",), defines=(("FACTOR", "4"),)),
    # blur_pass_<entries>[_linear] variants are declared by blur_pass_shaders() below
    "blur_composite": lambda: fullscreen_shader_info("blur_composite_frag.glsl", ("sharp", "blurred_frame"),
                                                     (("FLOAT", "strength"), ("VEC2", "inverse_size"))),
    "blur_composite_full": lambda: fullscreen_shader_info("blur_composite_frag.glsl", ("blurred_frame",),
                                                          (("VEC2", "inverse_size"),), defines=("FULL_STRENGTH",)),
    "copy": lambda: fullscreen_shader_info("copy_frag.glsl", ("source",)),
}


def blur_pass_name(entries: int, linear: bool) -> str:
    return f"blur_pass_{entries}{'_linear' if linear else ''}"


def _blur_pass_shaders() -> dict:
    """One variant per (centre + pairs) count and sampling mode: a compile-time loop bound
    unrolls; each compiles on first use only."""
    shaders = {}
    for taps in TAP_CHOICES:
        for linear in (False, True):
            entries = len(shader_taps(taps, 1.0, linear))
            defines = [("BLUR_ENTRIES", str(entries))] + (["LINEAR_SAMPLING"] if linear else [])
            shaders[blur_pass_name(entries, linear)] = (
                lambda d=tuple(defines): fullscreen_shader_info("blur_pass_frag.glsl", ("source",), defines=d,
                                                                uniform_block=BLUR_BLOCK))
    return shaders


def gaussian_weights(taps: int, sigma: float) -> np.ndarray:
    """float64 weights for offsets -R..R (R = (taps - 1) / 2), normalised to sum to 1.
    A sigma below 1e-3 texels is a delta: the blur leaves the image alone."""
    radius = (taps - 1) // 2
    offsets = np.arange(-radius, radius + 1, dtype=np.float64)
    if not math.isfinite(sigma) or sigma < 1e-3:
        return (offsets == 0).astype(np.float64)
    weights = np.exp(-0.5 * (offsets / sigma) ** 2)
    return weights / weights.sum()


def shader_taps(taps: int, sigma: float, linear_sampling: bool) -> np.ndarray:
    """(n, 2) rows of (offset in texels, weight) for blur_pass_frag: the centre, then one row
    per symmetric pair. With linear sampling, neighbouring taps i, i + 1 merge into one
    bilinear fetch at i + w(i+1) / (w(i) + w(i+1)) carrying both weights."""
    weights = gaussian_weights(taps, sigma)
    radius = (taps - 1) // 2
    side = weights[radius + 1:]  # offsets 1..R
    rows = [(0.0, weights[radius])]
    if not linear_sampling:
        rows += [(float(i + 1), float(w)) for i, w in enumerate(side)]
    else:
        for i in range(0, radius, 2):
            w1 = side[i]
            w2 = side[i + 1] if i + 1 < radius else 0.0
            total = w1 + w2
            offset = (i + 1) + (w2 / total if total > 0 else 0.0)
            rows.append((float(offset), float(total)))
    return np.array(rows, dtype=np.float64)


def fetches_per_pixel(taps: int, linear_sampling: bool, factor: int, strength: float = 1.0) -> float:
    """Texture fetches per output pixel of the whole chain (downscale, H, V, composite)."""
    pass_fetches = 1 + 2 * (len(shader_taps(taps, 1.0, linear_sampling)) - 1)
    downscale = (factor // 2) ** 2 if factor > 1 else 0  # one bilinear fetch per 2x2 block
    return (downscale + 2 * pass_fetches) / factor**2 + (1 if strength >= 1.0 else 2)


def pack_blur_data(direction, rows: np.ndarray) -> bytes:
    data = np.zeros(4 + 4 + 4 * MAX_BLUR_TAPS, np.float32)
    data[0:2] = direction
    data[4:8].view(np.int32)[:] = [len(rows), 0, 0, 0]
    block = data[8:].reshape(MAX_BLUR_TAPS, 4)
    block[:len(rows), 0:2] = rows
    return data.tobytes()


SHADERS.update(_blur_pass_shaders())


def passes(snapshot, graph) -> list[RenderPass]:
    settings = snapshot.settings.blur
    if settings is None:
        return []
    factor = settings.downscale
    color_format = snapshot.settings.target_format
    source = SCENE_COLOR
    chain = []
    if factor > 1:
        graph.declare("blur_down", TargetSpec(color_format, 1.0 / factor, clear=False))
        chain.append(RenderPass("blur_downscale", lambda ctx: _downscale(ctx, factor), writes=("blur_down",),
                                reads=(SCENE_COLOR,)))
        source = "blur_down"
    graph.declare("blur_h", TargetSpec(color_format, 1.0 / factor, clear=False))
    graph.declare("blur_v", TargetSpec(color_format, 1.0 / factor, clear=False))
    graph.declare(OUTPUT, TargetSpec(color_format, 1.0, clear=False))
    linear = settings.linear_sampling
    rows = shader_taps(settings.taps, settings.sigma / factor, linear)
    chain += [
        RenderPass("blur_horizontal", lambda ctx: _blur(ctx, source, "blur_h", (1.0, 0.0), rows, linear),
                   writes=("blur_h",), reads=(source,)),
        RenderPass("blur_vertical", lambda ctx: _blur(ctx, "blur_h", "blur_v", (0.0, 1.0), rows, linear),
                   writes=("blur_v",), reads=("blur_h",)),
        RenderPass("blur_upscale_composite", lambda ctx: _composite(ctx, settings.strength),
                   writes=(OUTPUT,), reads=(SCENE_COLOR, "blur_v")),
    ]
    graph.output = OUTPUT
    return chain


def _downscale(ctx: FrameContext, factor: int) -> None:
    def bind(shader):
        shader.uniform_sampler("source", ctx.textures[SCENE_COLOR])

    draw_fullscreen(ctx, f"blur_downscale_{factor}", "blur_down", bind)


def _blur(ctx: FrameContext, source: str, target: str, direction, rows: np.ndarray, linear: bool) -> None:
    from ..frame_data import uniform_buffer

    def bind(shader):
        ubo = uniform_buffer(pack_blur_data(direction, rows))
        shader.uniform_block("blur", ubo)
        shader.uniform_sampler("source", ctx.textures[source])
        return ubo  # alive until the draw

    draw_fullscreen(ctx, blur_pass_name(len(rows), linear), target, bind)


def _composite(ctx: FrameContext, strength: float) -> None:
    strength = float(min(max(strength, 0.0), 1.0)) if math.isfinite(strength) else 1.0

    def bind(shader):
        if strength < 1.0:
            shader.uniform_sampler("sharp", ctx.textures[SCENE_COLOR])
            shader.uniform_float("strength", strength)
        shader.uniform_sampler("blurred_frame", ctx.textures["blur_v"])
        output = ctx.textures[OUTPUT]
        shader.uniform_float("inverse_size", (1.0 / output.width, 1.0 / output.height))

    draw_fullscreen(ctx, "blur_composite_full" if strength >= 1.0 else "blur_composite", OUTPUT, bind)


def gaussian_blur_reference(image: np.ndarray, sigma: float, radius: int | None = None) -> np.ndarray:
    """float64 separable Gaussian of an (H, W, C) image with clamp-to-edge borders (the exact blur).
    radius defaults to ceil(4 sigma): the tails beyond hold < 1e-4 of the weight."""
    result = np.asarray(image, dtype=np.float64)
    radius = int(math.ceil(4.0 * sigma)) if radius is None else radius
    weights = gaussian_weights(2 * radius + 1, sigma)
    for axis in (0, 1):
        size = result.shape[axis]
        blurred = np.zeros_like(result)
        for offset, weight in zip(range(-radius, radius + 1), weights):
            blurred += weight * np.take(result, np.clip(np.arange(size) + offset, 0, size - 1), axis=axis)
        result = blurred
    return result
