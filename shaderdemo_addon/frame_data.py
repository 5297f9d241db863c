"""std140 packing of the uniform blocks declared in glsl/frame_data.glsl."""

from __future__ import annotations

import ctypes

import numpy as np

from .shaders import glsl_define, load_glsl

MAX_SUNS = glsl_define("frame_data.glsl", "MAX_SUNS")
MAX_LOCAL_LIGHTS = glsl_define("frame_data.glsl", "MAX_LOCAL_LIGHTS")
FRAME_DATA_GLSL = load_glsl("frame_data.glsl")
# Largest light colour x strength we upload: keeps every sum finite in float32.
MAX_LIGHT_VALUE = 1.0e6

Vec4 = ctypes.c_float * 4
Mat4 = ctypes.c_float * 16


class SunLightStd140(ctypes.Structure):
    _fields_ = [("direction", Vec4), ("color", Vec4)]


class LocalLightStd140(ctypes.Structure):
    _fields_ = [("position", Vec4), ("direction", Vec4), ("color", Vec4), ("params", Vec4)]


class FrameDataStd140(ctypes.Structure):
    _fields_ = [
        ("view_projection", Mat4),
        ("camera_position", Vec4),
        ("ambient", Vec4),
        ("counts", ctypes.c_int32 * 4),
        ("suns", SunLightStd140 * MAX_SUNS),
        ("local_lights", LocalLightStd140 * MAX_LOCAL_LIGHTS),
    ]


class ObjectDataStd140(ctypes.Structure):
    _fields_ = [("model", Mat4), ("normal_matrix", Mat4), ("wave", Vec4)]


def column_major(matrix) -> list[float]:
    """A 4x4 matrix (mathutils or numpy, row-major) as GLSL's column-major floats."""
    return np.asarray(matrix, dtype=np.float32).reshape(4, 4).T.ravel().tolist()


def finite_color(rgb) -> np.ndarray:
    """Light values made safe for float32 sums: NaN -> 0, clamped to [0, MAX_LIGHT_VALUE]."""
    values = np.nan_to_num(np.asarray(rgb, dtype=np.float64), nan=0.0, posinf=MAX_LIGHT_VALUE)
    return np.clip(values, 0.0, MAX_LIGHT_VALUE)


def pack_frame_data(camera, ambient, suns, local_lights, saturate: bool) -> bytes:
    """FrameData bytes from a CameraView, SunLight and LocalLight lists (truncated to the GLSL maxima)."""
    data = FrameDataStd140()
    data.view_projection[:] = column_major(camera.view_projection)
    if camera.is_orthographic:
        data.camera_position[:] = [*map(float, camera.towards_viewer), 0.0]
    else:
        data.camera_position[:] = [*map(float, camera.position[:3]), 1.0]
    data.ambient[:] = [*finite_color(ambient[:3]), 1.0]
    data.counts[:] = [min(len(suns), MAX_SUNS), int(bool(saturate)), min(len(local_lights), MAX_LOCAL_LIGHTS), 0]
    for slot, sun in zip(data.suns, suns[:MAX_SUNS]):
        slot.direction[:] = [*map(float, sun.direction_to_light[:3]), 0.0]
        slot.color[:] = [*finite_color(sun.color[:3]), 1.0]
    for slot, light in zip(data.local_lights, local_lights[:MAX_LOCAL_LIGHTS]):
        slot.position[:] = [*map(float, light.position[:3]), float(light.radius)]
        slot.direction[:] = [*map(float, light.axis[:3]), float(light.one_minus_cos_half)]
        slot.color[:] = [*finite_color(light.color[:3]), float(light.blend_width)]
        slot.params[:] = [float(light.range), float(light.falloff_code), float(light.specular_strength),
                          float(max(light.specular_hardness, 1.0))]
    return bytes(data)


def pack_object_data(model, normal_matrix, wave=(0.0, 0.0, 0.0, 0.0)) -> bytes:
    """ObjectData bytes; `wave` is (height, k, phase, mode), height 0 for no wave."""
    data = ObjectDataStd140()
    data.model[:] = column_major(model)
    data.normal_matrix[:] = column_major(normal_matrix)
    data.wave[:] = [float(v) for v in wave]
    return bytes(data)


def uniform_buffer(raw: bytes):
    """A GPU uniform buffer holding `raw` (std140 bytes)."""
    import gpu

    return gpu.types.GPUUniformBuf(gpu.types.Buffer("UBYTE", len(raw), raw))
