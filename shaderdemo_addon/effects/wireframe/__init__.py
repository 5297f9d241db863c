"""Wireframe toggle: the mesh's real edges (quads stay quads) as a line batch over the shading.

GLSL: wire_vert.glsl, wire_frag.glsl.
"""

from __future__ import annotations

import gpu

from ...draw import instancing
from ...draw.frame_data import object_vertex_glsl, scene_shader_info
from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, framebuffer, set_pass_state
from ...draw.mesh_buffers import mesh_buffers
from ...core.glsl_source import load_glsl

SHADER_NAME = "wireframe"
DEPTH_BIAS = 2.0e-4  # clip-space pull towards the camera so edges win over their own faces


def build_wire_shader() -> gpu.types.GPUShaderCreateInfo:
    info = scene_shader_info()
    info.push_constant("VEC4", "wire_color")
    info.push_constant("FLOAT", "depth_bias")
    info.vertex_in(0, "VEC3", "pos")
    info.fragment_out(0, "VEC4", "out_color")
    info.vertex_source(object_vertex_glsl("wire_vert.glsl"))
    info.fragment_source(load_glsl("wire_frag.glsl"))
    return info


SHADERS = {SHADER_NAME: build_wire_shader}


def passes(snapshot, plan, graph) -> list[RenderPass]:
    if not snapshot.values.wireframe.enabled or not any(o.entry.arrays.edge_count for o in snapshot.objects):
        return []
    runs = instancing.runs(snapshot.objects)  # one mesh's instances: one draw of its edges; once a frame
    return [RenderPass("wireframe", lambda ctx: draw_wireframe(ctx, runs), writes=(SCENE_COLOR, SCENE_DEPTH),
                       sparse=True)]


def mesh_arrays_needed(entry, values, frame_values) -> bool:
    """The edge batch is made from the mesh's vertices and edges (scene/mesh_cache.py keeps them till then)."""
    return frame_values.wireframe.enabled and (entry.buffers is None or not entry.buffers.edges_uploaded)


def draw_wireframe(ctx: FrameContext, runs) -> None:
    shader = ctx.shaders.get(SHADER_NAME)
    fb = framebuffer(ctx, (SCENE_COLOR,), SCENE_DEPTH)
    with fb.bind():
        set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS_EQUAL", depth_write=False)
        gpu.state.line_width_set(1.0)
        shader.bind()
        shader.uniform_block("frame", ctx.resources.frame_ubo)
        shader.uniform_float("wire_color", (*ctx.snapshot.values.wireframe.color[:3], 1.0))
        shader.uniform_float("depth_bias", DEPTH_BIAS)
        for run in runs:
            batch = mesh_buffers(ctx.meshes, run[0].entry, run[0].name).edge_batch(run[0].entry.arrays)
            if batch is None:
                continue
            instancing.bind(ctx, shader, run)
            instancing.draw(ctx, shader, batch, run, 0)
