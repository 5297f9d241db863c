"""The shader-binding resync every frame does before its first draw (a Mesa 22.3 workaround),
and the one-point shaders it draws with."""

from __future__ import annotations

import atexit

import gpu

from ..core.glsl_source import load_glsl

_resync: list = []  # two shaders, a 1x1 target and a one-point batch, made on first use, kept until exit


def resync_shader_bindings() -> None:
    """Two one-point draws with shaders of our own, done before a frame's first draw, so the
    driver's bound vertex and fragment shaders are again the ones Mesa's state cache believes.

    Why (measured on Mesa 22.3 llvmpipe, README: How it works, GPU contexts): F12 draws in the
    render's GPU context, Python and the viewport in another, and our shaders are drawn in both.
    Freeing a shader (a rebuild after a GLSL edit, `renderer.stop()`) while one context is
    current leaves its driver shaders of the other context as "zombies", which Mesa frees when
    that context is next released, with `bind_vs_state(NULL)` behind its state cache's back. The
    next draw there with the shader the cache still holds skips the bind and draws with no
    vertex shader: a segfault in GLBatch::draw (scripts/repro_zombie_shader_crash.py). The first
    shader here can never be the one the cache holds: it is never freed (no new shader can take
    its address) and never a context's last draw (the second one follows it); binding it and then
    our own shaders goes through the cache, which is then right again."""
    if not _resync:
        fmt = gpu.types.GPUVertFormat()
        fmt.attr_add(id="pos", comp_type="F32", len=2, fetch_mode="FLOAT")
        vbo = gpu.types.GPUVertBuf(fmt, 1)
        vbo.attr_fill("pos", ((0.0, 0.0),))
        _resync.extend([point_shader(0.0), point_shader(1.0), gpu.types.GPUTexture((1, 1), format="RGBA8"),
                        gpu.types.GPUBatch(type="POINTS", buf=vbo)])
        atexit.register(_resync.clear)  # freed while Blender is still whole; nothing draws after
    first, second, target, batch = _resync
    fb = gpu.types.GPUFrameBuffer(color_slots=(target,))  # framebuffers belong to a context: per frame
    with fb.bind():
        batch.draw(first)
        batch.draw(second)


def point_shader(value: float) -> gpu.types.GPUShader:
    """A shader drawing a vec2 `pos` in a constant colour `value`; each value is a shader of its own."""
    return gpu.shader.create_from_info(point_shader_info(value))


def point_shader_info(value: float) -> gpu.types.GPUShaderCreateInfo:
    """glsl/point_vert.glsl and point_frag.glsl with COLOR_VALUE `value`."""
    info = gpu.types.GPUShaderCreateInfo()
    info.define("COLOR_VALUE", repr(float(value)))
    info.vertex_in(0, "VEC2", "pos")
    info.fragment_out(0, "VEC4", "color")
    info.vertex_source(load_glsl("point_vert.glsl"))
    info.fragment_source(load_glsl("point_frag.glsl"))
    return info
