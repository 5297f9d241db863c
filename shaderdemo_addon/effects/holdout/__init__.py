"""Holdouts: objects drawn as holes in the frame (scene/visibility.py says which), alpha 0 and rgb 0
(premultiplied, as EEVEE's holdout), hiding what is behind them.

Drawn first, before every surface, with depth written: what lies behind a hole then fails the
depth test and what lies in front draws over it, in every later pass (opaque or blended) without
any of them knowing about holdouts. The shader is the wireframe's flat one (a constant colour,
waved like the faces), drawn over the triangles with no depth pull.
"""

from __future__ import annotations

from ...draw import instancing
from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, framebuffer, set_pass_state
from ...draw.mesh_buffers import mesh_buffers
from ..wireframe import SHADER_NAME as FLAT_SHADER

HOLE = (0.0, 0.0, 0.0, 0.0)


def passes(snapshot, plan, graph) -> list[RenderPass]:
    if not any(o.entry.arrays.triangle_count for o in snapshot.holdouts):
        return []
    runs = instancing.runs(snapshot.holdouts)  # once a frame: every sample draws the same runs
    return [RenderPass("holdouts", lambda ctx: draw_holdouts(ctx, runs), writes=(SCENE_COLOR, SCENE_DEPTH), sparse=True)]


def draw_holdouts(ctx: FrameContext, runs) -> None:
    shader = ctx.shaders.get(FLAT_SHADER)
    fb = framebuffer(ctx, (SCENE_COLOR,), SCENE_DEPTH)
    with fb.bind():
        set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS_EQUAL", depth_write=True)
        shader.bind()
        shader.uniform_block("frame", ctx.resources.frame_ubo)
        shader.uniform_float("wire_color", HOLE)
        shader.uniform_float("depth_bias", 0.0)
        for run in runs:
            ob = run[0]
            mesh_gpu = mesh_buffers(ctx.meshes, ob.entry, ob.name)
            instancing.bind(ctx, shader, run)
            for material_index, batch in mesh_gpu.triangle_batches.items():
                instancing.draw(ctx, shader, batch, run, len(ob.entry.arrays.triangles_by_material[material_index]))
