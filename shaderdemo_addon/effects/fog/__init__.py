"""Depth fog: a post effect that blends a fog colour over the frame by each pixel's view distance
(the depth target through glsl/lib/depth_lib.glsl), drawn over whatever holds the frame's colour
at its place in the post chain (before the blur: the fog is blurred with the scene).
GLSL: fog_frag.glsl.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...core.glsl_source import glsl_enum
from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass
from ...draw.fullscreen import draw_fullscreen, fullscreen_shader_info
from ...draw.depth_reconstruction import bind_depth, depth_block, view_depth_reference

FALLOFFS = glsl_enum("FOG_FALLOFF", {"LINEAR": 0, "EXPONENTIAL": 1})  # GLSL: FOG_FALLOFF_LINEAR, ...

SHADERS = {"fog": lambda: fullscreen_shader_info(
    "fog_frag.glsl", ("depth_texture",),
    (("VEC3", "fog_color"), ("FLOAT", "fog_start"), ("FLOAT", "fog_end"), ("FLOAT", "density"),
     ("INT", "falloff"), ("INT", "fog_background")), uniform_blocks=(depth_block(),))}


@dataclass(frozen=True)
class FogValues:
    """The fog's frame values (snapshot.values.fog), None when it is off or covers nothing."""

    color: tuple
    start: float
    end: float
    falloff: str
    density: float
    background: bool


def frame_values(record) -> FogValues | None:
    if not record.enabled or record.density <= 0.0:
        return None
    return FogValues(tuple(float(c) for c in record.color[:3]), float(record.start), float(record.end), record.falloff,
                     float(record.density), bool(record.background))


def passes(snapshot, plan, graph) -> list[RenderPass]:
    fog = snapshot.values.fog
    if fog is None:
        return []
    frame = graph.color_input()
    return [RenderPass("fog", lambda ctx: draw_fog(ctx, frame, fog), writes=(frame,), reads=(SCENE_DEPTH,))]


def draw_fog(ctx: FrameContext, frame: str, fog: FogValues) -> None:
    def bind(shader):
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        shader.uniform_float("fog_color", fog.color)
        shader.uniform_float("fog_start", fog.start)
        shader.uniform_float("fog_end", fog.end)
        shader.uniform_float("density", fog.density)
        shader.uniform_int("falloff", FALLOFFS[fog.falloff])
        shader.uniform_int("fog_background", int(fog.background))
        return bind_depth(shader, ctx)

    draw_fullscreen(ctx, "fog", frame, bind, blend="ALPHA_PREMULT")


def fog_amount_reference(window_depth, projection, fog: FogValues) -> np.ndarray:
    """float64 mirror of fog_frag.glsl's amount, per pixel of a window-depth image."""
    window_depth = np.asarray(window_depth, dtype=np.float64)
    t = np.maximum(view_depth_reference(window_depth, projection) - fog.start, 0.0) / max(fog.end - fog.start, 1e-6)
    curve = np.clip(t, 0.0, 1.0) if fog.falloff == "LINEAR" else 1.0 - np.exp(-3.0 * np.minimum(t, 64.0))
    return np.where(window_depth >= 1.0, fog.density if fog.background else 0.0, fog.density * curve)


def fog_reference(frame_rgba, window_depth, projection, fog: FogValues) -> np.ndarray:
    """The fogged frame in float64: premultiplied fog colour over the premultiplied frame."""
    amount = fog_amount_reference(window_depth, projection, fog)[..., None]
    fog_rgba = np.concatenate([np.broadcast_to(np.asarray(fog.color, dtype=np.float64), amount.shape[:-1] + (3,)),
                               np.ones(amount.shape)], axis=-1)
    return fog_rgba * amount + np.asarray(frame_rgba, dtype=np.float64) * (1.0 - amount)
