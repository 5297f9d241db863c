"""Screen-space outline: a post pass on the frame's depth and normals that outlines the objects
that ask for it, inner creases included. It runs, and the surface passes write normals, only
when some object uses it. GLSL: outline_edges_frag.glsl, outline_palette.glsl.
"""

from __future__ import annotations

import math

import gpu
import numpy as np

from ...draw.frame_data import uniform_buffer
from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass
from ...draw.fullscreen import draw_fullscreen, fullscreen_shader_info
from ...draw.view_depth import PUSH_CONSTANTS, bind_view_depth
from ...core.glsl_source import glsl_define, load_glsl
from ..lit import NORMALS_TARGET

DEPTH_THRESHOLD = 0.05  # a 5 % jump in view depth is an edge
CREASE_ANGLE = math.radians(40.0)  # normals further apart than this are a crease
MAX_SCREEN_OUTLINES = glsl_define("outline_palette.glsl", "MAX_SCREEN_OUTLINES")  # palette slots


def _build_edge_shader() -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info(
        "outline_edges_frag.glsl", ("normal_texture", "depth_texture"),
        (*PUSH_CONSTANTS, ("FLOAT", "depth_threshold"), ("FLOAT", "crease_cosine")),
        uniform_block=(load_glsl("outline_palette.glsl"), "OutlinePalette", "palette"))


SHADERS = {"outline_edges": _build_edge_shader}


def screen_outline_ids(snapshot) -> dict[int, int]:
    """Object index -> 1-based palette slot, for objects with a screen-space outline."""
    ids = {}
    for ob in snapshot.objects:
        if ob.values is not None and ob.values.outline.enabled and ob.values.outline.mode == "SCREEN":
            ids[ob.index] = min(len(ids) + 1, MAX_SCREEN_OUTLINES)
    return ids


def plan(snapshot, frame_plan, _cache) -> None:
    """The outlined objects' palette slots, which the surface passes write into the normals target."""
    frame_plan.outline_ids = screen_outline_ids(snapshot)
    if frame_plan.outline_ids:
        frame_plan.surface_outputs.add(NORMALS_TARGET)


def passes(snapshot, plan, graph) -> list[RenderPass]:
    if not plan.outline_ids:  # (the inspector's normals view alone needs no edge pass)
        return []
    ids, frame = plan.outline_ids, graph.color_input()
    return [RenderPass("outline_edges", lambda ctx: draw_edges(ctx, ids, frame), writes=(frame,),
                       reads=(NORMALS_TARGET, SCENE_DEPTH))]


def pack_palette(snapshot, outline_ids: dict) -> bytes:
    data = np.zeros((MAX_SCREEN_OUTLINES + 1, 4), np.float32)
    for ob in snapshot.objects:
        slot = outline_ids.get(ob.index)
        if slot:
            data[slot, :3] = ob.values.outline.color[:3]
            data[slot, 3] = max(float(ob.values.outline.width), 1.0)
    return data.tobytes()


def draw_edges(ctx: FrameContext, outline_ids: dict, frame: str) -> None:
    """The outline colour over the frame where an outlined object's edge is (the rest discarded)."""
    def bind(shader):
        palette = uniform_buffer(pack_palette(ctx.snapshot, outline_ids))
        shader.uniform_block("palette", palette)
        shader.uniform_sampler("normal_texture", ctx.textures[NORMALS_TARGET])
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        bind_view_depth(shader, ctx.snapshot.camera.projection)
        shader.uniform_float("depth_threshold", DEPTH_THRESHOLD)
        shader.uniform_float("crease_cosine", math.cos(CREASE_ANGLE))
        return palette

    draw_fullscreen(ctx, "outline_edges", frame, bind)
