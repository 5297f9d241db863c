"""Later samples shade only what changes: a frame's first sample shades every pixel; where its depth and
colour are smooth around a pixel (effects/sampling/sample_changes_frag.glsl: the rule), a later sample's
colour is the first sample's image read at that sample's jitter relative to the first, drawn at the
near plane before the surfaces so that no depth-tested surface shades the pixel again. The rest (edges,
creases, shading edges, highlights, textures, cel bands, shadow borders, grown by how far the samples'
jitters lie apart) is shaded by every sample as before.

Only where that is the same image: every pass a later sample runs says it draws depth-tested geometry
into the scene's colour and depth alone (RenderPass.sparse), nothing after them reads what they wrote
but the colour, and nothing varies per sample but the jitter. Depth of field, motion blur, render
passes, a pass that is not sparse, or an effect that asks (FramePlan.full_samples: say why) shade every
pixel of every sample; the stats say which (`sparse_samples`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gpu
import numpy as np

from ..draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, set_pass_state
from ..draw.fullscreen import draw_fullscreen_into
from ..effects.sampling import sample_offsets

MASK_FORMAT = "RGBA8"
MAX_REACH = 2  # pixels the samples' jitters may lie apart (filter size): further, every sample is shaded
ENABLED = True  # False: every sample shades every pixel (what benchmarks and tests compare with)


@dataclass(frozen=True)
class SparseSamples:
    """What later samples of a frame reuse: the first sample's jitter, how far a later one may lie from it
    (whole pixels, the dilation of the changing pixels) and the fraction of pixels they shade."""

    first_offset: tuple
    reach: int
    shaded: float = 1.0
    restore_depth: bool = False  # a pass after the samples' surfaces tests against their depth


def full_reason(parts, later_scene: list, pass_targets: dict, varies: bool, asked: tuple) -> str | None:
    """Why every pixel of every sample is shaded this frame, or None when later samples may shade only
    what changes."""
    if not ENABLED:
        return "sparse samples are off (render/sparse_samples.py: ENABLED)"
    if varies:
        return "depth of field or motion blur: every pixel changes between samples"
    if pass_targets:
        return "render passes are accumulated per sample"
    if asked:
        return "; ".join(asked)
    full = [p.name for p in later_scene if not p.sparse]
    if full:
        return f"{', '.join(full)} draw(s) every pixel per sample"
    if parts.scene_color != SCENE_COLOR:
        return "a post effect moves the colour before the samples are summed"
    written = {name for p in later_scene for name in p.writes} - {SCENE_COLOR, SCENE_DEPTH}
    readers = [p.name for p in (*parts.resolve, *parts.overlay) if set(p.reads) & written]
    if readers:
        return f"{', '.join(readers)} read(s) what the surfaces wrote besides the colour"
    return None


def plan_reuse(total: int, filter_size: float, parts) -> SparseSamples | None:
    """The reuse of a frame of `total` samples (None when its jitters lie more than MAX_REACH apart)."""
    offsets = sample_offsets(0, total, filter_size)
    reach = int(math.ceil(float(np.abs(offsets - offsets[0]).max()) - 1e-9)) if total > 1 else 0
    restore = any(SCENE_DEPTH in p.reads for p in (*parts.resolve, *parts.overlay))
    return SparseSamples(tuple(float(v) for v in offsets[0]), reach, 1.0, restore) if reach <= MAX_REACH else None


def find_changes(ctx: FrameContext, accumulation, reuse: SparseSamples, color, depth) -> SparseSamples:
    """After the first sample: keep its colour and mark the pixels later samples shade (1 in the mask);
    returns `reuse` with the fraction they are of the frame."""
    width, height = ctx.width, ctx.height
    first, mask = accumulation.texture("first", width, height), accumulation.texture("changes", width, height,
                                                                                     MASK_FORMAT)
    kinks = accumulation.texture("kinks", width, height, MASK_FORMAT)

    def changes(shader):
        shader.uniform_sampler("depth", depth)
        shader.uniform_sampler("color", color)

    def dilate(shader):
        shader.uniform_sampler("source", kinks)
        shader.uniform_int("reach", reuse.reach)

    def copy(shader):
        shader.uniform_sampler("source", color)
        shader.uniform_float("scale", 1.0)

    def copy_depth(shader):
        shader.uniform_sampler("source", depth)
        shader.uniform_float("scale", 1.0)

    draws = [("sample_changes", kinks, changes), ("sample_dilate", mask, dilate), ("sample_scale", first, copy)]
    if reuse.restore_depth:
        draws.append(("sample_scale", accumulation.texture("first_depth", width, height, "R32F"), copy_depth))
    for name, target, bind in draws:
        draw_fullscreen_into(gpu.types.GPUFrameBuffer(color_slots=(target,)), target, ctx.shaders.get(name),
                             ctx.resources.fullscreen_batch, bind)
        ctx.count_draw(1)
    fb = gpu.types.GPUFrameBuffer(color_slots=(mask,))
    buffer = gpu.types.Buffer("UBYTE", width * height * 4)
    with fb.bind():
        fb.read_color(0, 0, width, height, 4, 0, "UBYTE", data=buffer)
    shaded = float(np.count_nonzero(np.frombuffer(buffer, dtype=np.uint8)[::4] > 127)) / (width * height)
    return SparseSamples(reuse.first_offset, reuse.reach, shaded, reuse.restore_depth)


def reuse_first(ctx: FrameContext, accumulation, reuse: SparseSamples, offset) -> None:
    """Before a later sample's surfaces: the first sample's colour at this sample's jitter, at the near
    plane, where nothing changes (sample_reuse_frag.glsl)."""
    _draw_unchanged(ctx, accumulation, reuse, offset, "sample_reuse", "first", (ctx.textures[SCENE_COLOR],))


def restore_depth(ctx: FrameContext, accumulation, reuse: SparseSamples, offset) -> None:
    """After a later sample's surfaces, when a pass after them tests against the depth: the first sample's
    depth at this sample's jitter where nothing changed (sample_depth_frag.glsl), not the near plane."""
    _draw_unchanged(ctx, accumulation, reuse, offset, "sample_depth", "first_depth", ())


def _draw_unchanged(ctx: FrameContext, accumulation, reuse: SparseSamples, offset, shader_name: str, source: str,
                    colors: tuple) -> None:
    shift = (reuse.first_offset[0] - float(offset[0]), reuse.first_offset[1] - float(offset[1]))
    fmt = "R32F" if source == "first_depth" else "RGBA32F"

    def bind(shader):
        shader.uniform_sampler(source, accumulation.texture(source, ctx.width, ctx.height, fmt))
        shader.uniform_sampler("changes", accumulation.texture("changes", ctx.width, ctx.height, MASK_FORMAT))
        shader.uniform_float("shift", shift)

    fb = gpu.types.GPUFrameBuffer(depth_slot=ctx.textures[SCENE_DEPTH], color_slots=colors)
    shader = ctx.shaders.get(shader_name)
    with fb.bind():
        set_pass_state(fb, ctx.width, ctx.height, depth_test="ALWAYS", depth_write=True)
        shader.bind()
        bind(shader)
        ctx.resources.fullscreen_batch.draw(shader)
    gpu.state.depth_test_set("NONE")
    gpu.state.depth_mask_set(False)
    ctx.count_draw(1)
