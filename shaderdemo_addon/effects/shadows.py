"""Shadow maps for sun and spot lights: a depth pass from each light into a DEPTH_COMPONENT32F
target, then the surface shaders project each point into light space (divide by w) and
compare depths in GLSL (glsl/shadow_lib.glsl) with constant, slope-scaled and normal-offset
biases, filtered by none, PCF 3x3, PCF 5x5 or a Poisson disc.

Only when needed: no map for a light without use_shadow, none at all when nothing
receives or casts, and a map is re-rendered only when its light, its fit or a caster
changed (a static scene re-uses it across frames).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import gpu
import numpy as np

from ..frame_data import MAX_SHADOWS, scene_shader_info
from ..frame_graph import FrameContext, RenderPass, TargetSpec, set_pass_state
from ..shaders import load_glsl

FILTER_CODES = {"NONE": 0, "PCF3": 1, "PCF5": 2, "POISSON": 3}
MAX_SPOT_FOV = math.radians(170.0)  # a wider spot is clipped: points outside its frustum are lit
DEPTH_FORMAT = "DEPTH_COMPONENT32F"


def _build_depth_shader() -> gpu.types.GPUShaderCreateInfo:
    info = scene_shader_info(frame=False)
    info.push_constant("MAT4", "light_view_projection")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_source(load_glsl("shadow_depth_vert.glsl"))
    info.fragment_source(load_glsl("shadow_depth_frag.glsl"))
    return info


SHADERS = {"shadow_depth": _build_depth_shader}


@dataclass
class ShadowMap:
    """One light's shadow map this frame: how it was fitted and where it lives."""

    light: str
    slot: int
    view_projection: np.ndarray
    near: float
    far: float
    perspective: bool
    resolution: int
    texel_world: float  # world size of a texel (at unit distance for a spot)
    bias: tuple  # constant, slope, normal offset (texels)
    filter_code: int
    key: tuple  # what the map's content depends on
    light_vector: tuple = (0.0, 0.0, 1.0)  # direction towards a sun, or a spot's position
    texture: object = None
    needs_render: bool = True
    casters: tuple = ()


def _basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([0.0, 0.0, 1.0]) if abs(direction[2]) < 0.9 else np.array([1.0, 0.0, 0.0])
    right = np.cross(helper, direction)
    right /= np.linalg.norm(right)
    return right, np.cross(direction, right)


def _look_along(eye: np.ndarray, forward: np.ndarray) -> np.ndarray:
    """World -> view for a camera at `eye` looking along `forward` (its -Z)."""
    back = -forward / np.linalg.norm(forward)
    right, up = _basis(back)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = right, up, back
    view[:3, 3] = -view[:3, :3] @ eye
    return view


def _orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2] = 2 / (right - left), 2 / (top - bottom), -2 / (far - near)
    m[0, 3], m[1, 3], m[2, 3] = -(right + left) / (right - left), -(top + bottom) / (top - bottom), \
        -(far + near) / (far - near)
    return m


def _perspective(fov: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(fov / 2)
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = f
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def fit_sun(direction_to_light, receiver_corners, caster_corners):
    """Orthographic light view fitted to the receivers (x, y) and casters + receivers (depth)."""
    view = _look_along(np.zeros(3), -np.asarray(direction_to_light, dtype=np.float64))
    rec = receiver_corners @ view[:3, :3].T + view[:3, 3]
    both = np.concatenate([rec, caster_corners @ view[:3, :3].T + view[:3, 3]])
    low, high = rec[:, :2].min(axis=0), rec[:, :2].max(axis=0)
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 1e-6) * 1.02
    distance = -both[:, 2]  # along the light's travel
    span = max(float(distance.max() - distance.min()), 1e-6)
    near, far = float(distance.min()) - 0.01 * span, float(-rec[:, 2].min()) + 0.01 * span
    projection = _orthographic(centre[0] - half, centre[0] + half, centre[1] - half, centre[1] + half, near, far)
    return projection @ view, near, far, 2 * half


def fit_spot(light, receiver_corners, caster_corners):
    """Perspective from the spot along its axis, its cone (capped at 170 degrees) as the field of view."""
    view = _look_along(np.asarray(light.position, dtype=np.float64), np.asarray(light.axis, dtype=np.float64))
    both = np.concatenate([receiver_corners, caster_corners]) @ view[:3, :3].T + view[:3, 3]
    depth = -both[:, 2]
    far = max(float(depth.max()) * 1.01, 1e-3)
    if light.range > 0:
        far = min(far, float(light.range) * 1.01)
    near = min(max(float(depth[depth > 0].min()) * 0.99 if (depth > 0).any() else far * 1e-4, far * 1e-5, 1e-4),
               far * 0.5)
    fov = min(float(light.spot_size) * 1.05, MAX_SPOT_FOV)
    return _perspective(fov, near, far) @ view, near, far, 2 * math.tan(fov / 2)


class ShadowCache:
    """Depth textures kept across frames and render paths, keyed by (scene, light, slot): a map is
    re-rendered only when what it shows changed. Maps unused for `keep_frames` frames and
    `keep_seconds` (a deleted light, a scene no longer rendered) are freed."""

    keep_frames = 8
    keep_seconds = 30.0

    def __init__(self) -> None:
        self._maps: dict[tuple, list] = {}  # (scene, light, slot) -> [content key, texture, frame, seconds, name]
        self._frame = 0
        self.freed_this_frame: list[str] = []

    def begin_frame(self) -> None:
        self._frame += 1
        self.freed_this_frame = []

    def texture(self, key: tuple, content: tuple, resolution: int, name: str):
        """(depth texture, whether it must be rendered this frame)."""
        cached = self._maps.get(key)
        now = (self._frame, time.monotonic())
        if cached is not None and cached[0] == content:
            cached[2:4] = now
            return cached[1], False
        texture = gpu.types.GPUTexture((resolution, resolution), format=DEPTH_FORMAT)
        self._maps[key] = [content, texture, *now, name]
        return texture, True

    def end_frame(self) -> None:
        now = time.monotonic()
        for key, (_content, _texture, frame, seconds, name) in list(self._maps.items()):
            if self._frame - frame >= self.keep_frames and now - seconds >= self.keep_seconds:
                del self._maps[key]
                self.freed_this_frame.append(f"shadow map of {name}")

    def __len__(self) -> int:
        return len(self._maps)

    def clear(self) -> None:
        self._maps.clear()


def plan(snapshot, cache: ShadowCache) -> list[ShadowMap]:
    """Decide this frame's shadow maps (at most MAX_SHADOWS) and give each light its slot."""
    receivers = [o for o in snapshot.objects if o.settings.receive_shadows and o.entry.arrays.triangle_count]
    casters = [o for o in snapshot.objects if o.settings.cast_shadows and o.entry.arrays.triangle_count]
    lights = [light for light in (*snapshot.suns, *snapshot.local_lights) if light.casts_shadow]
    if not receivers or not casters or not lights:
        return []
    if len(lights) > MAX_SHADOWS:
        snapshot.warnings.append(f"{len(lights)} lights cast shadows: only the first {MAX_SHADOWS} do")
    receiver_corners = np.concatenate([o.world_bounds() for o in receivers])
    caster_corners = np.concatenate([o.world_bounds() for o in casters])
    settings = snapshot.settings
    caster_key = tuple((o.entry.version, o.model.tobytes(), o.wave.tobytes()) for o in casters)
    maps = []
    for slot, light in enumerate(lights[:MAX_SHADOWS]):
        resolution = light.shadow_resolution or settings.shadow_resolution
        if hasattr(light, "direction_to_light"):  # a SunLight
            matrix, near, far, texel_span = fit_sun(light.direction_to_light, receiver_corners, caster_corners)
            perspective = False
        else:
            matrix, near, far, texel_span = fit_spot(light, receiver_corners, caster_corners)
            perspective = True
        if not np.isfinite(matrix).all():
            snapshot.warnings.append(f"light '{light.name}': its shadow could not be fitted and is skipped")
            continue
        light.shadow_slot = slot
        key = (resolution, matrix.round(9).tobytes(), caster_key)
        shadow = ShadowMap(light=light.name, slot=slot, view_projection=matrix, near=near, far=far,
                           perspective=perspective, resolution=resolution, texel_world=texel_span / resolution,
                           bias=settings.shadow_bias, filter_code=FILTER_CODES[settings.shadow_filter], key=key,
                           casters=tuple(casters),
                           light_vector=tuple(float(v) for v in (light.position if perspective
                                                                 else light.direction_to_light)[:3]))
        shadow.texture, shadow.needs_render = cache.texture((snapshot.scene_uid, light.uid, slot), key, resolution,
                                                             light.name)
        maps.append(shadow)
    return maps


def linear_depth_reference(window_depth, near, far, perspective: bool) -> np.ndarray:
    """float64 mirror of shadow_lib.glsl's shadow_linear_depth: window depth -> distance from the light."""
    window_depth, near, far = (np.asarray(v, dtype=np.float64) for v in (window_depth, near, far))
    if not perspective:
        return near + window_depth * (far - near)
    return near * far / np.maximum((1.0 - window_depth) * far + window_depth * near, 1e-30)


def target_name(shadow: ShadowMap) -> str:
    return f"shadow_map:{shadow.light}"


def passes(snapshot, graph) -> list[RenderPass]:
    """A depth pass per map that must be re-rendered; every map is offered to the frame."""
    result = []
    for shadow in snapshot.shadow_maps:
        name = target_name(shadow)
        graph.provide(name, shadow.texture, TargetSpec(DEPTH_FORMAT))
        if shadow.needs_render:
            result.append(RenderPass(f"shadow_depth:{shadow.light}", lambda ctx, s=shadow: draw_depth(ctx, s),
                                     writes=(name,)))
    return result


def draw_depth(ctx: FrameContext, shadow: ShadowMap) -> None:
    shader = ctx.shaders.get("shadow_depth")
    fb = gpu.types.GPUFrameBuffer(depth_slot=shadow.texture)
    with fb.bind():
        set_pass_state(fb, shadow.resolution, shadow.resolution, depth_test="LESS_EQUAL", depth_write=True)
        fb.clear(depth=1.0)
        shader.bind()
        shader.uniform_float("light_view_projection", shadow.view_projection.T.ravel().tolist())
        for ob in shadow.casters:
            shader.uniform_block("object_data", ctx.resources["object_ubos"][ob.index])
            for material, batch in ctx.meshes.gpu_for(ob.entry, ob.name).triangle_batches.items():
                batch.draw(shader)
                ctx.count_draw(len(ob.entry.arrays.triangles_by_material[material]))
