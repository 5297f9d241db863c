"""Full-screen passes: one triangle covering the target, drawn with a fragment body from glsl/.

Shared by the blur chain, the screen-space outline and the pass inspector.
"""

from __future__ import annotations

from typing import Callable

import gpu

from .frame_graph import FrameContext, framebuffer, set_pass_state
from ..core.glsl_source import GlslText, load_glsl
from .shaders import shader_info


def fullscreen_shader_info(fragment: str, samplers: tuple[str, ...] = (), push_constants=(), defines=(),
                           uniform_block: tuple[str, str, str] | None = None,
                           outputs: tuple[str, ...] = ("out_color",),
                           uniform_blocks: tuple[tuple[str, str, str], ...] = ()) -> gpu.types.GPUShaderCreateInfo:
    """glsl/fullscreen_vert.glsl + `fragment`, FLOAT_2D samplers at slots 0.., push constants as
    (type, name), defines as NAME or (NAME, value), (typedef source, struct, instance name) uniform
    blocks at slots 0.. (`uniform_block`, then `uniform_blocks`: e.g. depth_reconstruction.depth_block()
    for depth_lib.glsl), and the vec4 outputs in slot order."""
    info = shader_info(defines)
    blocks = ((uniform_block,) if uniform_block is not None else ()) + tuple(uniform_blocks)
    typedefs = [typedef for typedef, _, _ in blocks]
    if len(typedefs) == 1:
        info.typedef_source(typedefs[0])
    elif typedefs:  # a create-info has one typedef text: joined, each line's origin kept
        info.typedef_source(GlslText("".join(t if t.endswith("\n") else t + "\n" for t in typedefs),
                                     [o for t in typedefs for o in _origins(t)]))
    for slot, (_, struct, instance) in enumerate(blocks):
        info.uniform_buf(slot, struct, instance)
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


def _origins(text: str) -> tuple:
    """Each line's origin of a typedef text (none known for a plain string)."""
    origins = getattr(text, "origins", None)
    return tuple(origins) if origins else (None,) * len(text.splitlines())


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
