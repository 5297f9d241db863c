"""Screen-space outline: a post pass on the frame's depth and normals that outlines the objects
that ask for it, inner creases included. It runs, and the surface passes write normals, only
when some object uses it. GLSL: glsl/outline_edges_frag.glsl, glsl/outline_palette.glsl.
"""

from __future__ import annotations

import math

import gpu
import numpy as np

from ..frame_data import uniform_buffer
from ..frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, framebuffer, set_pass_state
from ..shaders import load_glsl
from ..snapshot import MAX_SCREEN_OUTLINES
from .lit import NORMALS_TARGET

DEPTH_THRESHOLD = 0.05  # a 5 % jump in view depth is an edge
CREASE_ANGLE = math.radians(40.0)  # normals further apart than this are a crease


def _build_edge_shader() -> gpu.types.GPUShaderCreateInfo:
    info = gpu.types.GPUShaderCreateInfo()
    info.typedef_source(load_glsl("outline_palette.glsl"))
    info.uniform_buf(0, "OutlinePalette", "palette")
    info.sampler(0, "FLOAT_2D", "normal_texture")
    info.sampler(1, "FLOAT_2D", "depth_texture")
    info.push_constant("VEC4", "inverse_projection_z")
    info.push_constant("VEC4", "inverse_projection_w")
    info.push_constant("FLOAT", "depth_threshold")
    info.push_constant("FLOAT", "crease_cosine")
    info.vertex_in(0, "VEC2", "pos")
    info.fragment_out(0, "VEC4", "out_color")
    info.vertex_source(load_glsl("fullscreen_vert.glsl"))
    info.fragment_source(load_glsl("outline_edges_frag.glsl"))
    return info


SHADERS = {"outline_edges": _build_edge_shader}


def passes(snapshot, graph) -> list[RenderPass]:
    if not snapshot.needs_normals:
        return []
    return [RenderPass("outline_edges", draw_edges, writes=(SCENE_COLOR,), reads=(NORMALS_TARGET, SCENE_DEPTH))]


def pack_palette(snapshot) -> bytes:
    data = np.zeros((MAX_SCREEN_OUTLINES + 1, 4), np.float32)
    for ob in snapshot.objects:
        slot = snapshot.outline_ids.get(ob.index)
        if slot:
            data[slot, :3] = ob.settings.outline_color[:3]
            data[slot, 3] = max(float(ob.settings.outline_width), 1.0)
    return data.tobytes()


def draw_edges(ctx: FrameContext) -> None:
    shader = ctx.shaders.get("outline_edges")
    inverse_projection = np.linalg.inv(ctx.snapshot.camera.projection)
    palette = uniform_buffer(pack_palette(ctx.snapshot))
    fb = framebuffer(ctx, (SCENE_COLOR,))
    with fb.bind():
        set_pass_state(fb, ctx.width, ctx.height, depth_test="NONE", depth_write=False)
        shader.bind()
        shader.uniform_block("palette", palette)
        shader.uniform_sampler("normal_texture", ctx.textures[NORMALS_TARGET])
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        shader.uniform_float("inverse_projection_z", inverse_projection[2].tolist())
        shader.uniform_float("inverse_projection_w", inverse_projection[3].tolist())
        shader.uniform_float("depth_threshold", DEPTH_THRESHOLD)
        shader.uniform_float("crease_cosine", math.cos(CREASE_ANGLE))
        ctx.resources["fullscreen_batch"].draw(shader)
        ctx.count_draw(1)
