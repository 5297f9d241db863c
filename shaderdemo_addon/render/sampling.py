"""Several samples per pixel: a frame's passes in three parts (RenderPass.stage, draw/frame_graph.py).

- FRAME passes (shadow depth) run once, before the samples: nothing they draw sees the camera (a
  shadow map of objects that move during the shutter is drawn per sample instead: effects/shadows).
- SAMPLE passes before the first RESOLVE pass (surfaces, hulls, the screen-space outline, the
  wireframe) run once per sample with the camera jittered (effects/sampling: only the camera part of
  the frame's uniform block is re-packed), through its lens point and at its shutter time
  (render/sample_cameras.py: depth of field, motion blur), and their colour is added to a float32
  accumulation.
- Render passes for the compositor (draw/pass_outputs.py) are accumulated beside the colour: the
  mean of the samples (AVERAGE), or the first sample's value (FIRST: depth and indices, which are
  not averaged across edges; a pass that makes only those runs in the first sample alone).
- RESOLVE passes (the blur) run once on the accumulated image, divided by the sample count.
- SAMPLE passes after them (the light widgets, which draw over the blurred frame) draw per sample
  into a transparent overlay of their own, accumulated too and composited over the result, so their
  lines are smooth and unblurred.

Snapshot, extraction, tessellation, hulls, plan and uniform packing happen before this, once per
frame. One sample runs the passes exactly as a frame without sampling does (the same image). The
viewport accumulates across redraws: `Accumulation` keeps the sums and the key of what they show,
one sample is added per redraw, and any change of the key starts again.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace

import gpu

from ..draw.frame_data import object_uniform_buffers, uniform_buffer, with_view_projection
from ..draw.frame_graph import (FRAME, RESOLVE, SAMPLE, SCENE_COLOR, SCENE_DEPTH, FrameContext, FrameGraph,
                                SampleCamera, TexturePool)
from ..draw.fullscreen import draw_fullscreen_into
from ..draw.pass_outputs import AVERAGE, FIRST
from ..effects.sampling import sample_offsets, sample_turn
from ..scene.snapshot import all_objects
from . import sparse_samples
from .sample_cameras import FrameSamples, sample_view

ACCUMULATION_FORMAT = "RGBA32F"


class Accumulation:
    """The float sums of a frame's samples (its colour and its overlay), how many they hold and the key
    of the frame they belong to; the viewport keeps one across redraws."""

    def __init__(self) -> None:
        self.key = None
        self.count = 0
        self.sparse = None  # render/sparse_samples.py SparseSamples: what later samples reuse of the first
        self._textures: dict[str, object] = {}

    def restart(self, key) -> None:
        self.key, self.count, self.sparse = key, 0, None

    def texture(self, name: str, width: int, height: int, fmt: str = ACCUMULATION_FORMAT):
        texture = self._textures.get(name)
        if texture is None or (texture.width, texture.height) != (width, height):
            texture = self._textures[name] = gpu.types.GPUTexture((width, height), format=fmt)
        return texture

    def free(self) -> None:
        self._textures.clear()
        self.key, self.count, self.sparse = None, 0, None


@dataclass
class FrameParts:
    """A frame graph's passes by when they run (see the module's docstring)."""

    once: list  # FRAME
    scene: list  # SAMPLE before the first RESOLVE
    resolve: list  # RESOLVE
    overlay: list  # SAMPLE after the first RESOLVE
    scene_color: str  # where the scene passes leave the colour: the accumulation goes back there
    overlay_targets: set  # the targets the overlay passes draw over (an overlay texture stands in)


def frame_parts(graph: FrameGraph) -> FrameParts:
    passes = graph.passes
    first = next((i for i, p in enumerate(passes) if p.stage == RESOLVE), len(passes))
    overlay = [i for i in range(first, len(passes)) if passes[i].stage == SAMPLE]
    return FrameParts(
        once=[p for p in passes if p.stage == FRAME],
        scene=[p for p in passes[:first] if p.stage == SAMPLE],
        resolve=[p for p in passes[first:] if p.stage == RESOLVE],
        overlay=[passes[i] for i in overlay],
        scene_color=graph.color_before[first] if first < len(passes) else graph.output,
        overlay_targets={graph.color_before[i] for i in overlay})


def draw_samples(graph: FrameGraph, ctx: FrameContext, pool: TexturePool, clear_color: tuple, total: int,
                 filter_size: float, accumulation: Accumulation | None = None, per_call: int | None = None,
                 between_samples=None, pass_outputs=(), camera_samples: FrameSamples | None = None,
                 full_samples: tuple = ()) -> dict:
    """Run the frame's passes for `total` samples (the viewport: `per_call` more samples into
    `accumulation`, none once it holds `total`); returns the frame's stats with `samples` (how many
    the image holds), `samples_target` and `samples_cancelled`: between_samples(done, total), asked
    after each sample but the last, said stop. The targets of `pass_outputs` (PassOutput) hold
    their passes' samples afterwards, averaged or the first. Every pass sees the sample it draws in
    `ctx.sample` (SampleCamera: its index, the count, its jittered projection and the camera's own);
    FRAME and RESOLVE passes see index 0 and the camera's own projection. `camera_samples`: what the
    samples vary besides the jitter (render/sample_cameras.py: the lens, the shutter; None: nothing).
    Later samples shade only what changes unless something needs every pixel (render/sparse_samples.py;
    `full_samples`: the effects' reasons, FramePlan.full_samples); `sparse_samples` in the stats says
    which, and the fraction of pixels they shade."""
    stats = graph.begin(ctx)
    accumulation = accumulation if accumulation is not None else Accumulation()
    camera = ctx.snapshot.camera
    ctx.sample = SampleCamera.of_camera(camera, 0, max(total, 1))
    if total <= 1:  # today's frame, exactly (and nothing accumulated: a viewport redraws it anew)
        stats = graph.execute(ctx, pool, clear_color, stats=stats)
        stats.update(samples=1, samples_target=1, samples_cancelled=False, sample_ms=[], sparse_samples=None)
        return stats
    parts = frame_parts(graph)
    varying = camera_samples if camera_samples is not None and camera_samples.total == total else FrameSamples(total)
    first = accumulation.count
    count = max(0, min(total - first, total if per_call is None else per_call))
    cancelled, sample_ms = False, []
    pass_targets = {o.target: o.samples for o in pass_outputs if o.samples in (AVERAGE, FIRST)}
    read = {name for p in graph.passes for name in p.reads}
    later_scene = [p for p in parts.scene if not _first_sample_only(p, pass_targets, read)]
    full = sparse_samples.full_reason(parts, later_scene, pass_targets, varying.varies, tuple(full_samples))
    reuse = sparse_samples.plan_reuse(total, filter_size, parts) if full is None else None
    if full is None and reuse is None:
        full = "the film filter spreads the samples' jitters too far apart"
    if first == 0 or full is not None:
        accumulation.sparse = None
    if count:
        graph.execute(ctx, pool, clear_color, parts.once, stats)
    raw = ctx.resources.frame_raw
    objects = all_objects(ctx.snapshot)
    overlay = pool.acquire(ctx.width, ctx.height, ACCUMULATION_FORMAT) if parts.overlay and count else None
    for index, offset in zip(range(first, first + count), sample_offsets(first, count, filter_size)):
        if index > first:
            if between_samples is not None and between_samples(index, total):
                cancelled = True
                break
            graph.clear_targets(ctx, clear_color)
        start = time.perf_counter()
        if index > 0 and accumulation.sparse is not None:
            for name in (SCENE_COLOR, SCENE_DEPTH):
                graph.target(name, ctx, pool, clear_color, stats)
            sparse_samples.reuse_first(ctx, accumulation, accumulation.sparse, offset)
        sample = sample_view(varying, ctx.snapshot, index, offset, ctx.width, ctx.height)
        ctx.sample = sample.camera
        view_projection = sample.camera.view_projection
        eye = sample.eye if varying.varies else None  # (the frame's own, already packed, otherwise)
        ctx.resources = replace(ctx.resources, frame_ubo=uniform_buffer(with_view_projection(raw, view_projection, eye,
                                                                                         sample_turn(index))),
                                object_ubos=object_uniform_buffers(objects, view_projection,
                                                                   ctx.resources.object_effect_blocks,
                                                                   ctx.snapshot.values.passes.light_groups,
                                                                   sample.transforms, sample.effect_blocks),
                                view_projection=view_projection)
        graph.execute(ctx, pool, clear_color, parts.scene if index == 0 else later_scene, stats)
        if index > 0 and accumulation.sparse is not None and accumulation.sparse.restore_depth:
            sparse_samples.restore_depth(ctx, accumulation, accumulation.sparse, offset)
        scene_color = graph.target(parts.scene_color, ctx, pool, clear_color, stats)  # (the background alone)
        if index == 0 and reuse is not None:
            accumulation.sparse = sparse_samples.find_changes(
                ctx, accumulation, reuse, scene_color, graph.target(SCENE_DEPTH, ctx, pool, clear_color, stats))
        _scale_into(ctx, scene_color, accumulation.texture("color", ctx.width, ctx.height),
                    1.0, "NONE" if index == 0 else "ADDITIVE_PREMULT")
        for name, samples in pass_targets.items():
            if samples == AVERAGE or index == 0:
                _scale_into(ctx, graph.target(name, ctx, pool, clear_color, stats),
                            accumulation.texture(f"pass {name}", ctx.width, ctx.height), 1.0,
                            "NONE" if index == 0 else "ADDITIVE_PREMULT")
        if parts.overlay:
            _clear(overlay)
            for name in parts.overlay_targets:
                ctx.textures[name] = overlay
            graph.execute(ctx, pool, clear_color, parts.overlay, stats)
            _scale_into(ctx, overlay, accumulation.texture("overlay", ctx.width, ctx.height), 1.0,
                        "NONE" if index == 0 else "ADDITIVE_PREMULT")
            for name in parts.overlay_targets:
                del ctx.textures[name]
        accumulation.count = index + 1
        sample_ms.append((time.perf_counter() - start) * 1000.0)
    ctx.sample = SampleCamera.of_camera(camera, 0, total)
    _resolve(graph, ctx, pool, clear_color, parts, accumulation, stats, pass_targets)
    ran = set(stats["passes"])
    stats["passes"] = [p.name for p in graph.passes if p.name in ran]  # in the frame's order, not the runs'
    stats.update(samples=accumulation.count, samples_target=total, samples_cancelled=cancelled,
                 sample_ms=sample_ms, sparse_samples={
                     "shaded": accumulation.sparse.shaded if accumulation.sparse is not None else 1.0,
                     "full": full})
    return stats


def _first_sample_only(render_pass, pass_targets: dict, read: set) -> bool:
    """A pass whose only use is FIRST render passes (the depth, the indices) runs in the first sample
    alone: it writes one of them, no averaged pass, nothing a pass reads (`read`)."""
    writes = set(render_pass.writes)
    return (any(pass_targets.get(name) == FIRST for name in writes)
            and not any(pass_targets.get(name) == AVERAGE for name in writes) and not writes & read)


def _resolve(graph, ctx, pool, clear_color, parts: FrameParts, accumulation: Accumulation, stats: dict,
             pass_targets: dict) -> None:
    """The accumulated colour divided by the count where the scene passes leave it (and each render
    pass's accumulation into its target), the RESOLVE passes on it, and the accumulated overlay over the result."""
    start = time.perf_counter()
    scale = 1.0 / max(accumulation.count, 1)
    scene_color = graph.target(parts.scene_color, ctx, pool, clear_color, stats)
    _scale_into(ctx, accumulation.texture("color", ctx.width, ctx.height), scene_color, scale, "NONE")
    for name, samples in pass_targets.items():
        _scale_into(ctx, accumulation.texture(f"pass {name}", ctx.width, ctx.height),
                    graph.target(name, ctx, pool, clear_color, stats), scale if samples == AVERAGE else 1.0, "NONE")
    stats["ms"]["samples_resolve"] = (time.perf_counter() - start) * 1000.0
    accumulated = ["color", *(["overlay"] if parts.overlay else []), *(f"pass {n}" for n in pass_targets)]
    for name in accumulated:
        texture = accumulation.texture(name, ctx.width, ctx.height)
        stats["textures"].append({"name": f"samples_{name}", "size": [texture.width, texture.height],
                                  "format": ACCUMULATION_FORMAT, "bytes": texture.width * texture.height * 16})
    graph.execute(ctx, pool, clear_color, parts.resolve, stats)
    if parts.overlay:
        _scale_into(ctx, accumulation.texture("overlay", ctx.width, ctx.height), ctx.textures[graph.output], scale,
                    "ALPHA_PREMULT")


def _scale_into(ctx: FrameContext, source, target, scale: float, blend: str) -> None:
    """`source` x `scale` into `target`: written (blend NONE), added, or composited over it."""
    def bind(shader):
        shader.uniform_sampler("source", source)
        shader.uniform_float("scale", scale)

    fb = gpu.types.GPUFrameBuffer(color_slots=(target,))
    draw_fullscreen_into(fb, target, ctx.shaders.get("sample_scale"), ctx.resources.fullscreen_batch, bind, blend)
    gpu.state.blend_set("NONE")
    ctx.count_draw(1)


def _clear(texture) -> None:
    fb = gpu.types.GPUFrameBuffer(color_slots=(texture,))
    with fb.bind():
        fb.clear(color=(0.0, 0.0, 0.0, 0.0))
