"""The fuzz probe: glsl/fuzz_probe_vert.glsl run on many inputs at once (shaderdemo_addon.probe)."""

from __future__ import annotations

import gpu
import numpy as np

from shaderdemo_addon.effects.cel import MAX_CEL_BANDS
from shaderdemo_addon.frame_data import pack_frame_data, pack_object_data, scene_shader_info, uniform_buffer
from shaderdemo_addon.probe import run_point_probe
from shaderdemo_addon.shaders import compile_shader, load_glsl

_shader = None


def probe_shader():
    global _shader
    if _shader is None:
        interface = gpu.types.GPUStageInterfaceInfo("fuzz_probe_interface")
        interface.flat("VEC4", "probe_first")
        interface.flat("VEC4", "probe_second")
        info = scene_shader_info((("MAX_CEL_BANDS", str(MAX_CEL_BANDS)),))
        for name in ("width", "height", "cel_band_count"):
            info.push_constant("INT", name)
        info.push_constant("FLOAT", "cel_thresholds", MAX_CEL_BANDS)
        info.push_constant("FLOAT", "cel_factors", MAX_CEL_BANDS)
        for slot, name in enumerate(("a", "b", "c")):
            info.vertex_in(slot, "VEC4", name)
        info.vertex_out(interface)
        info.fragment_out(0, "VEC4", "out_first")
        info.fragment_out(1, "VEC4", "out_second")
        info.vertex_source(load_glsl("fuzz_probe_vert.glsl"))
        info.fragment_source(load_glsl("fuzz_probe_frag.glsl"))
        _shader = compile_shader(info)
    return _shader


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
        object_ubo = uniform_buffer(pack_object_data(np.eye(4), np.eye(4)))
        shader.uniform_block("frame", frame_ubo)
        shader.uniform_block("object_data", object_ubo)
        shader.uniform_int("cel_band_count", len(factors))
        for name, values in (("cel_thresholds", thresholds), ("cel_factors", factors)):
            padded = np.zeros(MAX_CEL_BANDS)
            padded[:len(values)] = values
            shader.uniform_vector_float(shader.uniform_from_name(name),
                                        gpu.types.Buffer("FLOAT", MAX_CEL_BANDS, padded.tolist()), 1, MAX_CEL_BANDS)
        return frame_ubo, object_ubo

    first, second = run_point_probe(probe_shader(), {"a": a, "b": b, "c": c}, 2, bind)
    return first, second
