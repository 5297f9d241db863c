"""Full-screen passes: one triangle covering the target, drawn with a fragment body from glsl/.

Shared by the blur chain, the screen-space outline and the pass inspector.
"""

from __future__ import annotations

from typing import Callable

import gpu

from .frame_graph import FrameContext, framebuffer, set_pass_state
from ..core.glsl_source import load_glsl
from .shaders import shader_info


def fullscreen_shader_info(fragment: str, samplers: tuple[str, ...] = (), push_constants=(), defines=(),
                           uniform_block: tuple[str, str, str] | None = None,
                           outputs: tuple[str, ...] = ("out_color",)) -> gpu.types.GPUShaderCreateInfo:
    """glsl/fullscreen_vert.glsl + `fragment`, FLOAT_2D samplers at slots 0.., push constants as
    (type, name), defines as NAME or (NAME, value), an optional (typedef source, struct,
    instance name) uniform block at slot 0, and the vec4 outputs in slot order."""
    info = shader_info(defines)
    if uniform_block is not None:
        typedef, struct, instance = uniform_block
        info.typedef_source(typedef)
        info.uniform_buf(0, struct, instance)
    for index, name in enumerate(samplers):
        info.sampler(index, "FLOAT_2D", name)
    for kind, name in push_constants:
        info.push_constant(kind, name)
    info.vertex_in(0, "VEC2", "pos")
    for slot, name in enumerate(outputs):
        info.fragment_out(slot, "VEC4", name)
    info.vertex_source(load_glsl("fullscreen_vert.glsl"))
    info.fragment_source(load_glsl(fragment))
    return info


def draw_fullscreen(ctx: FrameContext, shader_name: str, target: str, bind: Callable, blend: str = "NONE") -> None:
    """Draw the full-screen triangle into `target`; bind(shader) sets the inputs and returns
    whatever must stay alive until the draw (uniform buffers). `blend`: a gpu.state blend mode
    (e.g. 'ALPHA_PREMULT' to draw premultiplied colour over the frame)."""
    draw_fullscreen_into(framebuffer(ctx, (target,)), ctx.textures[target], ctx.shaders.get(shader_name),
                         ctx.resources.fullscreen_batch, bind, blend)
    ctx.count_draw(1)


def draw_fullscreen_into(fb, texture, shader, batch, bind: Callable, blend: str = "NONE") -> None:
    """draw_fullscreen outside a frame: into framebuffer `fb` whose colour target is `texture`."""
    with fb.bind():
        set_pass_state(fb, texture.width, texture.height, depth_test="NONE", depth_write=False, blend=blend)
        shader.bind()
        keep_alive = bind(shader)
        batch.draw(shader)
    del keep_alive
