"""GPU probes: tests/glsl/fuzz_probe_vert.glsl, wave_probe_vert.glsl and world_probe_vert.glsl run on many
inputs at once (shaderdemo_addon.draw.probe), the GLSL itself against the float64 references."""

from __future__ import annotations

import gpu
import numpy as np

from shaderdemo_addon.effects.cel import MAX_CEL_BANDS, cel_block
from shaderdemo_addon.draw.composition import composition
from shaderdemo_addon.draw.frame_data import pack_frame_data, pack_object_data, scene_shader_info, uniform_buffer
from shaderdemo_addon.draw.probe import run_point_probe
from shaderdemo_addon.core.glsl_source import load_glsl
from shaderdemo_addon.draw.shaders import compile_shader

_shader = None


def probe_shader():
    global _shader
    if _shader is None:
        interface = gpu.types.GPUStageInterfaceInfo("fuzz_probe_interface")
        interface.flat("VEC4", "probe_first")
        interface.flat("VEC4", "probe_second")
        info = scene_shader_info((("MAX_CEL_BANDS", str(MAX_CEL_BANDS)),))
        for name in ("width", "height"):
            info.push_constant("INT", name)
        for slot, name in enumerate(("a", "b", "c")):
            info.vertex_in(slot, "VEC4", name)
        info.vertex_out(interface)
        info.fragment_out(0, "VEC4", "out_first")
        info.fragment_out(1, "VEC4", "out_second")
        info.vertex_source(load_glsl("fuzz_probe_vert.glsl"))
        info.fragment_source(load_glsl("fuzz_probe_frag.glsl"))
        _shader = compile_shader(info)
    return _shader


def wave_probe_shader():
    """Built per call, as the wave tests call it a few times only."""
    interface = gpu.types.GPUStageInterfaceInfo("wave_probe_interface")
    interface.flat("VEC3", "probe_position")
    interface.flat("VEC3", "probe_normal")
    info = scene_shader_info(frame=False)
    info.push_constant("INT", "width")
    info.push_constant("INT", "height")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(1, "VEC3", "nor")
    info.vertex_out(interface)
    info.fragment_out(0, "VEC4", "out_position")
    info.fragment_out(1, "VEC4", "out_normal")
    info.vertex_source(load_glsl("wave_probe_vert.glsl"))
    info.fragment_source(load_glsl("wave_probe_frag.glsl"))
    return compile_shader(info)


def wave_on_gpu(positions: np.ndarray, normals: np.ndarray, wave_params) -> tuple[np.ndarray, np.ndarray]:
    """wave_displace() run on the GPU for each (position, normal): what the shader computes."""
    def bind(shader):
        ubo = uniform_buffer(pack_object_data(np.eye(4), np.eye(4), effect_data=composition().block({"wave": wave_params})))
        shader.uniform_block("object_data", ubo)
        return ubo

    moved, normal = run_point_probe(wave_probe_shader(), {"pos": positions, "nor": normals}, 2, bind)
    return moved[:, :3], normal[:, :3]


def world_on_gpu(rays: np.ndarray, normals: np.ndarray, world) -> tuple[np.ndarray, np.ndarray]:
    """(world_radiance(ray.xyz, ray.w), world_ambient(normal)) on the GPU for a WorldLight `world`
    (effects/world: its radiance atlas texture, diffuse coefficients and sun). Built per call."""
    interface = gpu.types.GPUStageInterfaceInfo("world_probe_interface")
    interface.flat("VEC4", "probe_first")
    interface.flat("VEC4", "probe_second")
    info = scene_shader_info()
    info.push_constant("INT", "width")
    info.push_constant("INT", "height")
    info.sampler(0, "FLOAT_2D", "world_radiance_atlas")
    info.vertex_in(0, "VEC4", "a")
    info.vertex_in(1, "VEC4", "b")
    info.vertex_out(interface)
    info.fragment_out(0, "VEC4", "out_first")
    info.fragment_out(1, "VEC4", "out_second")
    info.vertex_source(load_glsl("world_probe_vert.glsl"))
    info.fragment_source(load_glsl("fuzz_probe_frag.glsl"))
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
        object_ubo = uniform_buffer(pack_object_data(np.eye(4), np.eye(4), effect_data=composition().block({"cel": bands})))
        shader.uniform_block("frame", frame_ubo)
        shader.uniform_block("object_data", object_ubo)
        return frame_ubo, object_ubo

    first, second = run_point_probe(probe_shader(), {"a": a, "b": b, "c": c}, 2, bind)
    return first, second
