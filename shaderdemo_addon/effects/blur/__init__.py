"""Gaussian blur post-process: the original's chain of separate passes.

frame (scene_color) -> blur_downscale (factor 1, 1/2 or 1/4; skipped at 1) -> blur_horizontal
-> blur_vertical -> blur_upscale_composite (bilinear upscale and mix over the frame). The
upscale is done by the composite's bilinear fetch: a separate full-resolution pass would
fill the frame once more for the same pixels. Weights come from the CPU in float64,
normalised to sum to 1. Colours are premultiplied (Blender's convention), so blurring
RGBA gives no dark halos at transparent edges. With whole-texel taps the two pixels of a 2x2
quad along the pass share their fetches (R + 1 instead of 2R + 1 each), where this GPU's
derivatives allow it exactly (checked once per process).

GLSL: blur_downscale_frag.glsl, blur_pass_frag.glsl, blur_composite_frag.glsl,
blur_data.glsl, glsl/fullscreen_vert.glsl.

The Pre-Blur render pass (when the frame is asked for it): the image the blur reads, read after the
samples are resolved (PassOutput RESOLVED). With the blur on it is the blur's input target itself,
which nothing writes after the blur (the widgets draw over the blur's output, the inspector into its
own), so it costs nothing; with the blur off it is a copy of the colour at the blur's place in the
chain (one RESOLVE pass, "pre_blur_copy": the light widgets after it then draw as an overlay, as they
do over a blurred frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...draw.frame_graph import RESOLVE, FrameContext, RenderPass, TargetSpec, read_pixels
from ...draw.pass_outputs import RESOLVED, PassOutput
from ...draw.fullscreen import draw_fullscreen, draw_fullscreen_into, fullscreen_shader_info
from ...core.glsl_source import glsl_define, load_glsl

MAX_BLUR_TAPS = glsl_define("blur_data.glsl", "MAX_BLUR_TAPS")
TAP_CHOICES = (5, 9, 13, 25)
OUTPUT = "blur_output"
PRE_BLUR_NAME = "Pre-Blur"  # the render pass (scene/render_passes.py: OURS)
PRE_BLUR = "pass_pre_blur"  # with the blur off: the colour at its place, copied


SHADERS = {
    "blur_downscale_2": lambda: fullscreen_shader_info("blur_downscale_frag.glsl", ("source",), defines=(("FACTOR", "2"),)),
    "blur_downscale_4": lambda: fullscreen_shader_info("blur_downscale_frag.glsl", ("source",), defines=(("FACTOR", "4"),)),
    # blur_pass_<entries>[_linear] variants are declared by blur_pass_shaders() below
    "blur_composite": lambda: fullscreen_shader_info("blur_composite_frag.glsl", ("sharp", "blurred_frame"),
                                                     (("FLOAT", "strength"), ("VEC2", "inverse_size"))),
    "blur_composite_full": lambda: fullscreen_shader_info("blur_composite_frag.glsl", ("blurred_frame",),
                                                          (("VEC2", "inverse_size"),), defines=("FULL_STRENGTH",)),
}


def blur_block() -> tuple[str, str, str]:
    """The BlurData uniform block for fullscreen_shader_info, read when a shader is built."""
    return (load_glsl("blur_data.glsl"), "BlurData", "blur")


def blur_pass_name(entries: int, variant: str = "") -> str:
    """variant: "" (whole-texel taps per pixel), "linear", "quad_x" or "quad_y" (quad-shared)."""
    return f"blur_pass_{entries}{'_' + variant if variant else ''}"


def _blur_pass_shaders() -> dict:
    """One variant per tap-row count and sampling mode: a compile-time loop bound unrolls; each
    compiles on first use only."""
    shaders = {}
    modes = {"": (), "linear": ("LINEAR_SAMPLING",), "quad_x": ("QUAD_SHARED",), "quad_y": ("QUAD_SHARED", "AXIS_Y")}
    for taps in TAP_CHOICES:
        for variant, flags in modes.items():
            entries = len(shader_taps(taps, 1.0, variant == "linear"))
            defines = (("BLUR_ENTRIES", str(entries)),) + flags
            shaders[blur_pass_name(entries, variant)] = (
                lambda d=defines: fullscreen_shader_info("blur_pass_frag.glsl", ("source",), defines=d,
                                                         uniform_block=blur_block()))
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


def quad_taps(taps: int, sigma: float) -> np.ndarray:
    """(R + 1, 2) rows for the QUAD_SHARED pass, one per offset k = -R, -R + 2, ..., R that a pixel
    fetches itself (the second pixel of a pair mirrored, -k): w(k) for its own result and w(k - 1),
    the weight its partner (one texel towards +k) gives that texel (w = 0 beyond R). The kernel
    is symmetric, so the mirrored pixel uses the same rows."""
    weights = gaussian_weights(taps, sigma)
    radius = (taps - 1) // 2
    w = np.concatenate([weights[radius:], [0.0]])  # w[|k|] for |k| = 0..R + 1
    k = np.arange(-radius, radius + 1, 2)
    return np.stack([w[np.abs(k)], w[np.abs(k - 1)]], axis=1)


def fetches_per_pixel(taps: int, linear_sampling: bool, factor: int, strength: float = 1.0,
                      quad_shared: bool = False) -> float:
    """Texture fetches per output pixel of the whole chain (downscale, H, V, composite)."""
    entries = len(shader_taps(taps, 1.0, linear_sampling))
    pass_fetches = entries if quad_shared and not linear_sampling else 1 + 2 * (entries - 1)
    downscale = (factor // 2) ** 2 if factor > 1 else 0  # one bilinear fetch per 2x2 block
    return (downscale + 2 * pass_fetches) / factor**2 + (1 if strength >= 1.0 else 2)


def pack_blur_data(direction, rows: np.ndarray) -> bytes:
    data = np.zeros(4 + 4 + 4 * MAX_BLUR_TAPS, np.float32)
    data[0:2] = direction
    data[4:8].view(np.int32)[:] = [len(rows), 0, 0, 0]
    block = data[8:].reshape(MAX_BLUR_TAPS, 4)
    block[:len(rows), :rows.shape[1]] = rows
    return data.tobytes()


SHADERS.update(_blur_pass_shaders())


@dataclass(frozen=True)
class BlurValues:
    """The blur's frame values (snapshot.values.blur), None when it is off."""

    downscale: int  # 1, 2 or 4
    taps: int
    sigma: float  # full-resolution pixels
    linear_sampling: bool
    strength: float


def frame_values(record) -> BlurValues | None:
    if not record.enabled:
        return None
    return BlurValues(int(record.downscale), int(record.taps), float(record.sigma), record.linear_sampling,
                      float(record.strength))


def pre_blur_passes(snapshot, plan, graph) -> list[RenderPass]:
    """The Pre-Blur render pass, when asked: the blur's input as it is (blur on), or a copy of the
    colour at the blur's place (off), read after the samples are resolved."""
    if PRE_BLUR_NAME not in plan.render_passes:
        return []
    frame = graph.color_input()
    if snapshot.values.blur is not None:
        plan.pass_outputs.append(PassOutput(PRE_BLUR_NAME, frame, (0, 1, 2, 3), RESOLVED))
        return []
    graph.declare(PRE_BLUR, TargetSpec(snapshot.values.target_format, clear=False))
    plan.pass_outputs.append(PassOutput(PRE_BLUR_NAME, PRE_BLUR, (0, 1, 2, 3), RESOLVED))

    def copy(ctx: FrameContext) -> None:
        def bind(shader):
            shader.uniform_sampler("source", ctx.textures[frame])
            shader.uniform_float("scale", 1.0)

        draw_fullscreen(ctx, "sample_scale", PRE_BLUR, bind)  # effects/sampling's texel copy

    return [RenderPass("pre_blur_copy", copy, writes=(PRE_BLUR,), reads=(frame,), stage=RESOLVE)]


def passes(snapshot, plan, graph) -> list[RenderPass]:
    settings = snapshot.values.blur
    pre_blur = pre_blur_passes(snapshot, plan, graph)
    if settings is None:
        return pre_blur
    factor = settings.downscale
    color_format = snapshot.values.target_format
    frame = source = graph.color_input()
    chain = []
    if factor > 1:
        graph.declare("blur_down", TargetSpec(color_format, 1.0 / factor, clear=False))
        chain.append(RenderPass("blur_downscale", lambda ctx: _downscale(ctx, frame, factor), writes=("blur_down",),
                                reads=(frame,), stage=RESOLVE))
        source = "blur_down"
    graph.declare("blur_h", TargetSpec(color_format, 1.0 / factor, clear=False))
    graph.declare("blur_v", TargetSpec(color_format, 1.0 / factor, clear=False))
    graph.declare(OUTPUT, TargetSpec(color_format, 1.0, clear=False))
    taps, sigma, linear = settings.taps, settings.sigma / factor, settings.linear_sampling
    chain += [
        RenderPass("blur_horizontal", lambda ctx: _blur(ctx, source, "blur_h", "x", taps, sigma, linear),
                   writes=("blur_h",), reads=(source,), stage=RESOLVE),
        RenderPass("blur_vertical", lambda ctx: _blur(ctx, "blur_h", "blur_v", "y", taps, sigma, linear),
                   writes=("blur_v",), reads=("blur_h",), stage=RESOLVE),
        RenderPass("blur_upscale_composite", lambda ctx: _composite(ctx, frame, settings.strength),
                   writes=(OUTPUT,), reads=(frame, "blur_v"), stage=RESOLVE),
    ]
    graph.push_color(OUTPUT)
    return chain  # RESOLVE: once on the accumulated samples (a blur of their mean is the mean of their blurs)


def _downscale(ctx: FrameContext, frame: str, factor: int) -> None:
    def bind(shader):
        shader.uniform_sampler("source", ctx.textures[frame])

    draw_fullscreen(ctx, f"blur_downscale_{factor}", "blur_down", bind)


def _blur(ctx: FrameContext, source: str, target: str, axis: str, taps: int, sigma: float, linear: bool) -> None:
    if linear:
        variant, rows = "linear", shader_taps(taps, sigma, True)
    elif quad_sharing_enabled and quad_sharing_exact(ctx):
        variant, rows = f"quad_{axis}", quad_taps(taps, sigma)
    else:
        variant, rows = "", shader_taps(taps, sigma, False)
    draw_fullscreen(ctx, blur_pass_name(len(rows), variant), target, _pass_inputs(ctx.textures[source], axis, rows))


def _pass_inputs(source, axis: str, rows: np.ndarray):
    """The bind(shader) of a blur pass: its weights and the texture it blurs."""
    from ...draw.frame_data import uniform_buffer

    def bind(shader):
        ubo = uniform_buffer(pack_blur_data((1.0, 0.0) if axis == "x" else (0.0, 1.0), rows))
        shader.uniform_block("blur", ubo)
        shader.uniform_sampler("source", source)
        return ubo  # alive until the draw

    return bind


quad_sharing_enabled = True  # the benchmark switches it off to measure what it buys
quad_sharing_verified: bool | None = None  # set by the first check: None until then


def quad_sharing_exact(ctx: FrameContext) -> bool:
    """Whether QUAD_SHARED passes equal the per-pixel ones on this GPU: they need fine derivatives
    (per row and per column of a quad), which GLSL leaves to the driver. Checked once per process on
    a 7 x 5 random image (odd sizes: the last pair is cut by the edge), both axes, 5 taps."""
    global quad_sharing_verified
    if quad_sharing_verified is None:
        quad_sharing_verified = _quad_sharing_matches(ctx.shaders, ctx.resources.fullscreen_batch)
    return quad_sharing_verified


def _quad_sharing_matches(shaders, batch) -> bool:
    import gpu


    width, height = 7, 5
    image = np.random.default_rng(0).random((height, width, 4), dtype=np.float32)
    source = gpu.types.GPUTexture((width, height), format="RGBA32F",
                                  data=gpu.types.Buffer("FLOAT", image.size, image.ravel()))
    target = gpu.types.GPUTexture((width, height), format="RGBA32F")
    fb = gpu.types.GPUFrameBuffer(color_slots=(target,))
    for axis in ("x", "y"):
        results = []
        for variant, rows in (("", shader_taps(5, 1.0, False)), (f"quad_{axis}", quad_taps(5, 1.0))):
            draw_fullscreen_into(fb, target, shaders.get(blur_pass_name(len(rows), variant)), batch,
                                 _pass_inputs(source, axis, rows))
            results.append(read_pixels(target))
        if not (np.isfinite(results[1]).all() and np.abs(results[0] - results[1]).max() < 1e-5):
            return False
    return True


def _composite(ctx: FrameContext, frame: str, strength: float) -> None:
    def bind(shader):
        if strength < 1.0:
            shader.uniform_sampler("sharp", ctx.textures[frame])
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
