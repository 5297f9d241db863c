"""Evaluate GLSL on many inputs at once: one point per input, results written to float targets.

For tests and accuracy reports, so they check the shipped GLSL itself, not a copy of it.
"""

from __future__ import annotations

from typing import Callable

import gpu
import numpy as np

from .shader_bindings import resync_shader_bindings


def run_point_probe(shader, inputs: dict[str, np.ndarray], outputs: int, bind: Callable) -> list[np.ndarray]:
    """Draw one point per row of `inputs` (attribute name -> (n, k) float array) with `shader`,
    which must place point i at texel (i % width, i / width) of `outputs` RGBA32F targets
    (push constants `width`, `height`); bind(shader) sets everything else. Returns one
    (n, 4) array per target."""
    count = len(next(iter(inputs.values())))
    width = min(count, 256)
    height = -(-count // width)
    fmt = gpu.types.GPUVertFormat()
    for name, values in inputs.items():
        fmt.attr_add(id=name, comp_type="F32", len=values.shape[1], fetch_mode="FLOAT")
    vbo = gpu.types.GPUVertBuf(fmt, count)
    for name, values in inputs.items():
        vbo.attr_fill(name, np.ascontiguousarray(values, dtype=np.float32))
    targets = [gpu.types.GPUTexture((width, height), format="RGBA32F") for _ in range(outputs)]
    fb = gpu.types.GPUFrameBuffer(color_slots=targets)
    results = []
    resync_shader_bindings()  # before the first draw, as every frame does (shader_bindings)
    with fb.bind():
        gpu.state.viewport_set(0, 0, width, height)
        gpu.state.depth_test_set("NONE")
        gpu.state.blend_set("NONE")
        gpu.state.point_size_set(1.0)  # one texel per point: a Workbench render on Blender 4.2 leaves larger points set
        fb.clear(color=(0.0, 0.0, 0.0, 0.0))
        shader.bind()
        shader.uniform_int("width", width)
        shader.uniform_int("height", height)
        keep_alive = bind(shader)  # uniform buffers must outlive the draw
        gpu.types.GPUBatch(type="POINTS", buf=vbo).draw(shader)
        for slot in range(outputs):
            buffer = gpu.types.Buffer("FLOAT", width * height * 4)
            fb.read_color(0, 0, width, height, 4, slot, "FLOAT", data=buffer)
            results.append(np.frombuffer(buffer, dtype=np.float32).reshape(-1, 4)[:count].copy())
    del keep_alive
    return results
