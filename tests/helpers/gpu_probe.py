"""GPU probes: tests/glsl/fuzz_probe_vert.glsl, wave_probe_vert.glsl and world_probe_vert.glsl run on many
inputs at once (shaderdemo_addon.draw.probe), the GLSL itself against the float64 references."""

from __future__ import annotations

import gpu
import numpy as np

from shaderdemo_addon.effects.cel import MAX_CEL_BANDS, cel_block
from shaderdemo_addon.draw.composition import composition
from shaderdemo_addon.draw.frame_data import (pack_frame_data, pack_object_data, scene_shader_info, single_object_blocks,
                                              uniform_buffer)
from shaderdemo_addon.draw.probe import run_point_probe
from shaderdemo_addon.core.glsl_source import load_glsl
from shaderdemo_addon.draw.shaders import compile_shader

_shader = None


def point_probe_info(name: str, varyings, inputs, outputs, vertex: str, fragment: str, frame: bool = True,
                     defines=(), samplers=()):
    """A one-point-per-input probe's create-info (draw/probe.py run_point_probe): flat (type, name)
    varyings, vertex inputs and vec4 outputs in slot order, FLOAT_2D samplers, the frame block or not."""
    interface = gpu.types.GPUStageInterfaceInfo(f"{name}_interface")
    for kind, varying in varyings:
        interface.flat(kind, varying)
    info = scene_shader_info(defines, frame=frame)
    for push in ("width", "height"):
        info.push_constant("INT", push)
    for slot, sampler in enumerate(samplers):
        info.sampler(slot, "FLOAT_2D", sampler)
    for slot, (kind, attribute) in enumerate(inputs):
        info.vertex_in(slot, kind, attribute)
    info.vertex_out(interface)
    for slot, output in enumerate(outputs):
        info.fragment_out(slot, "VEC4", output)
    info.vertex_source(load_glsl(vertex))
    info.fragment_source(load_glsl(fragment))
    return info


def probe_shader():
    global _shader
    if _shader is None:
        _shader = compile_shader(point_probe_info(
            "fuzz_probe", (("VEC4", "probe_first"), ("VEC4", "probe_second")),
            (("VEC4", "a"), ("VEC4", "b"), ("VEC4", "c")), ("out_first", "out_second"), "fuzz_probe_vert.glsl",
            "fuzz_probe_frag.glsl", defines=(("MAX_CEL_BANDS", str(MAX_CEL_BANDS)),)))
    return _shader


def wave_probe_shader():
    """Built per call, as the wave tests call it a few times only."""
    return compile_shader(point_probe_info(
        "wave_probe", (("VEC3", "probe_position"), ("VEC3", "probe_normal")), (("VEC3", "pos"), ("VEC3", "nor")),
        ("out_position", "out_normal"), "wave_probe_vert.glsl", "wave_probe_frag.glsl", frame=False))


def wave_on_gpu(positions: np.ndarray, normals: np.ndarray, wave_params) -> tuple[np.ndarray, np.ndarray]:
    """wave_displace() run on the GPU for each (position, normal): what the shader computes."""
    def bind(shader):
        blocks = single_object_blocks(pack_object_data(np.eye(4), np.eye(4),
                                                       effect_data=composition().block({"wave": wave_params})))
        blocks.bind(shader, 0)
        return blocks

    moved, normal = run_point_probe(wave_probe_shader(), {"pos": positions, "nor": normals}, 2, bind)
    return moved[:, :3], normal[:, :3]


def world_on_gpu(rays: np.ndarray, normals: np.ndarray, world) -> tuple[np.ndarray, np.ndarray]:
    """(world_radiance(ray.xyz, ray.w), world_ambient(normal)) on the GPU for a WorldLight `world`
    (effects/world: its radiance atlas texture, diffuse coefficients and sun). Built per call."""
    info = point_probe_info("world_probe", (("VEC4", "probe_first"), ("VEC4", "probe_second")),
                            (("VEC4", "a"), ("VEC4", "b")), ("out_first", "out_second"), "world_probe_vert.glsl",
                            "fuzz_probe_frag.glsl", samplers=("world_radiance_atlas",))
    shader = compile_shader(info)

    def bind(shader):
        frame_ubo = uniform_buffer(pack_frame_data(_NoCamera, [0.0] * 3, [], [], False, world=world))
        shader.uniform_block("frame", frame_ubo)
        shader.uniform_sampler("world_radiance_atlas", world.radiance)
        return frame_ubo

    padded = np.concatenate([normals, np.zeros((len(normals), 1))], axis=1)
    radiance, ambient = run_point_probe(shader, {"a": rays, "b": padded}, 2, bind)
    return radiance[:, :3], ambient[:, :3]


class _NoCamera:  # FrameData is declared by a probe but its camera is not read
    view_projection = np.eye(4)
    position = np.zeros(3)
    is_orthographic = False


def release() -> None:
    """Free the cached shader while the GPU context still exists (a GPU object left for
    interpreter shutdown crashes Blender's exit)."""
    global _shader
    _shader = None


def run(a: np.ndarray, b: np.ndarray, c: np.ndarray, thresholds, factors) -> tuple[np.ndarray, np.ndarray]:
    class NoCamera:  # FrameData is declared by the probe but nothing in it is read
        view_projection = np.eye(4)
        position = np.zeros(3)
        is_orthographic = False

    def bind(shader):
        frame_ubo = uniform_buffer(pack_frame_data(NoCamera, [0.0] * 3, [], [], True))
        bands = cel_block(thresholds, factors, soft=False)  # the cel effect's ObjectData members
        object_blocks = single_object_blocks(pack_object_data(np.eye(4), np.eye(4), effect_data=composition().block({"cel": bands})))
        shader.uniform_block("frame", frame_ubo)
        object_blocks.bind(shader, 0)
        return frame_ubo, object_blocks

    first, second = run_point_probe(probe_shader(), {"a": a, "b": b, "c": c}, 2, bind)
    return first, second
