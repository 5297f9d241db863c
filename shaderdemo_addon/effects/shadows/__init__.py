"""Shadow maps for sun and spot lights: a depth pass from each light into a DEPTH_COMPONENT32F
target, then the surface shaders project each point into light space (divide by w) and
compare depths in GLSL (shadow_lib.glsl) with constant, slope-scaled and normal-offset
biases, filtered by none, PCF 3x3, PCF 5x5 or a Poisson disc, and softened by the light's size
(softness.py: PCSS, compiled in only for a light whose penumbra can pass the filter). A material whose
shadow goes through its alpha is drawn with its own caster shader (alpha_casters.py).

A sun's map holds 1-4 cascades fitted to what the camera sees (cascades.py), one tile each;
the shader picks the cascade by the point's view distance and fades between neighbours in a
blend band. A spot has one perspective map along its cone.

A light's map is drawn from its light-linking blockers alone (scene/light_linking.py: every
caster when it has none). Only when needed: no map for a light without use_shadow or whose
blockers hold no caster, none at all when nothing receives or casts, none for a sun when the
camera sees no receiver, and a map is
re-rendered only when its light, its fit (for a sun: the camera) or a caster changed
(a static scene re-uses it across frames). With motion blur, a map with a caster that moves during the
shutter (render/sample_cameras.py: FramePlan.changing) is drawn once per sample, with the casters where
they are at that sample's time, and the boxes it is fitted to cover each moving object's whole path.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field

import gpu
import numpy as np

from ...draw.composition import composition
from ...draw import instancing
from ...draw.frame_data import MAX_SHADOWS, NO_SPLIT, object_vertex_glsl, scene_shader_info
from ...draw.frame_graph import FRAME, SAMPLE, FrameContext, RenderPass, TargetSpec, set_pass_state
from ...draw.mesh_buffers import mesh_buffers
from ...core.glsl_source import glsl_enum, load_glsl
from ...scene.light_reach import CORNERS, local_corners, world_corners
from . import alpha_casters, cascades, point_faces, softness
from .shadow_cache import DEPTH_FORMAT, ShadowCache

FILTER_CODES = glsl_enum("SHADOW_FILTER", {"NONE": 0, "PCF3": 1, "PCF5": 2, "POISSON": 3})  # GLSL: SHADOW_FILTER_PCF3
MAX_SPOT_FOV = math.radians(170.0)  # a wider spot is clipped: points outside its frustum are lit


def _build_depth_shader() -> gpu.types.GPUShaderCreateInfo:
    info = scene_shader_info(frame=False)
    info.push_constant("MAT4", "light_view_projection")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_source(object_vertex_glsl("shadow_depth_vert.glsl"))
    info.fragment_source(load_glsl("shadow_depth_frag.glsl"))
    return info


SHADERS = {"shadow_depth": _build_depth_shader, "shadow_depth_alpha": alpha_casters.build_shader}
OBJECT_DATA = (("VEC4", "shadow_receiver"),)  # x: 1 where the object receives shadows (shadow_lib.glsl)


def object_data(ob) -> np.ndarray:
    return np.array([float(ob.values.shadows.receive), 0.0, 0.0, 0.0])


@dataclass(frozen=True)
class ShadowValues:
    """The scene's shadow settings for a frame (snapshot.values.shadows)."""

    resolution: int
    filter: str  # a FILTER_CODES name
    bias: tuple  # constant, slope-scaled, normal offset, in shadow-map texels
    cascades: tuple  # a sun's cascades: count, split lambda, blend, max distance


def frame_values(record) -> ShadowValues:
    return ShadowValues(int(record.resolution), record.filter,
                        (float(record.bias_constant), float(record.bias_slope), float(record.normal_offset)),
                        (int(record.cascade_count), float(record.cascade_lambda), float(record.cascade_blend),
                         float(record.max_distance)))


@dataclass
class ShadowMap:
    """One light's shadow map this frame: a spot's single view, or a sun's cascades (cascades.py),
    each drawn into its own tile of the map (1 cascade: the whole map; 2: side by side; 3-4: 2 x 2,
    so a sun's map is never larger than its Shadow Map resolution)."""

    light: str
    slot: int
    perspective: bool
    resolution: int  # side of one cascade's tile, texels
    cascades: list  # cascades.CascadeFit (a spot: one, covering every distance)
    bias: tuple  # constant, slope, normal offset (texels)
    filter_code: int
    key: tuple  # what the map's content depends on
    light_vector: tuple = (0.0, 0.0, 1.0)  # direction towards a sun, or a spot's position
    view_distance: tuple = (0.0, 0.0, 0.0, 0.0)  # a point's view distance: dot(xyz, p) + w (the camera's)
    texture: object = None
    needs_render: bool = True
    casters: tuple = ()  # per cascade: the casters whose bounds reach its tile
    is_sun: bool = False
    is_point: bool = False  # six faces (point_faces.py), tiles of a 3 x 2 map
    light_view: np.ndarray = field(default_factory=lambda: np.eye(4))  # a sun's world -> light space
    source: object = field(default=None, compare=False, repr=False)  # the snapshot's SunLight or LocalLight
    cascade_ms: list = field(default_factory=list)  # depth-pass milliseconds of each cascade, when rendered
    per_sample: bool = False  # a caster moves during the shutter, or is dithered: drawn again every sample
    light_size: float = 0.0  # a sun's tan(angle / 2), a spot's or point's radius (softness.py)
    soft: bool = False  # its penumbra can reach past the hard filter: the soft lookup is compiled in

    @property
    def columns(self) -> int:
        return point_faces.COLUMNS if self.is_point else min(len(self.cascades), 2)

    @property
    def size(self) -> tuple[int, int]:
        """The map's (width, height) in texels: the cascades' (or a point light's faces') tiles."""
        rows = 2 if len(self.cascades) > 2 else 1
        return self.resolution * self.columns, self.resolution * rows

    def tile_origin(self, index: int) -> tuple[int, int]:
        return (index % self.columns) * self.resolution, (index // self.columns) * self.resolution

    @property
    def cascaded(self) -> bool:
        """A sun's map with 2-4 cascades (the shader's cascade path; a single map takes the other)."""
        return self.is_sun and len(self.cascades) > 1

    @property
    def view_projection(self) -> np.ndarray:
        return self.cascades[0].view_projection

    @property
    def texel_world(self) -> float:
        return self.cascades[0].texel_world

    def describe(self) -> dict:
        """What the stats say of this map."""
        return {"light": self.light, "rendered": self.needs_render, "resolution": self.resolution,
                "size": list(self.size), "soft": self.soft, "light_size": self.light_size,
                "cascades": [{"index": c.index, "from": c.start, "to": c.end, "blend": c.blend,
                              "world_size": c.world_size, "texel_world": c.texel_world,
                              "casters": len(self.casters[c.index]),
                              "ms": self.cascade_ms[c.index] if c.index < len(self.cascade_ms) else None}
                             for c in self.cascades] if self.is_sun else []}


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


def _perspective(fov: float, near: float, far: float) -> np.ndarray:
    f = 1.0 / math.tan(fov / 2)
    m = np.zeros((4, 4))
    m[0, 0] = m[1, 1] = f
    m[2, 2], m[2, 3] = (far + near) / (near - far), 2 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def sun_view(direction_to_light) -> np.ndarray:
    """World -> light space of a sun: a rotation only (looking along the light from the origin), so a
    cascade's texel grid is anchored to the world and does not move with the camera."""
    return _look_along(np.zeros(3), -np.asarray(direction_to_light, dtype=np.float64))


FILTER_RADIUS = {"NONE": 0, "PCF3": 1, "PCF5": 2, "POISSON": 2}  # texels a lookup reaches around its texel
# How a sun's map is fitted: "VIEW" (cascades fitted to what the camera sees) or "RECEIVERS" (the fit
# before cascades: one map over every receiver, whatever the camera sees), kept for the accuracy
# report's comparison.
SUN_FIT = "VIEW"


def fit_receivers(direction_to_light, receiver_corners, caster_corners, resolution: int) -> list:
    """One orthographic map fitted to all receivers (x, y) and casters + receivers (depth)."""
    view = sun_view(direction_to_light)
    rec = receiver_corners @ view[:3, :3].T + view[:3, 3]
    both = np.concatenate([rec, caster_corners @ view[:3, :3].T + view[:3, 3]])
    low, high = rec[:, :2].min(axis=0), rec[:, :2].max(axis=0)
    centre, half = (low + high) / 2, max(float((high - low).max()) / 2, 1e-6) * 1.02
    distance = -both[:, 2]  # along the light's travel
    span = max(float(distance.max() - distance.min()), 1e-6)
    near, far = float(distance.min()) - 0.01 * span, float(-rec[:, 2].min()) + 0.01 * span
    rect = (centre[0] - half, centre[1] - half, centre[0] + half, centre[1] + half)
    projection = cascades._orthographic(rect[0], rect[2], rect[1], rect[3], near, far)
    return [cascades.CascadeFit(index=0, view_projection=projection @ view, near=near, far=far, world_size=2 * half,
                                texel_world=2 * half / resolution, start=0.0, end=NO_SPLIT, blend=0.0, rect=rect,
                                projection=projection)]


def fit_sun(light, snapshot, receiver_boxes, caster_boxes, resolution: int) -> list:
    """The sun's cascades for this frame's camera (cascades.fit_cascades with the scene's settings)."""
    settings = snapshot.values.shadows
    if SUN_FIT == "RECEIVERS":
        return fit_receivers(light.direction_to_light, receiver_boxes.reshape(-1, 3), caster_boxes.reshape(-1, 3),
                             resolution)
    _count, weight, blend, max_distance = settings.cascades
    count = 1 if snapshot.camera.is_orthographic else int(_count)
    pad = FILTER_RADIUS[settings.filter] + settings.bias[2] + 2.0
    return cascades.fit_cascades(snapshot.camera, sun_view(light.direction_to_light), receiver_boxes, caster_boxes,
                                 int(count), float(weight), float(blend), resolution, pad, float(max_distance))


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


def world_boxes(objects) -> np.ndarray:
    """(N, 8, 3) world corners of the objects' bounds, widened by their vertex_reach (light_reach.world_corners:
    1000 objects 15 ms -> 1 ms against DrawObject.world_bounds one by one), an object that moves across the
    shutter boxed along its path."""
    local = local_corners(objects)
    boxes = world_corners(objects, local)
    for i, ob in enumerate(objects):
        if ob.motion is not None:  # the box around its corners along the whole shutter
            steps = len(ob.motion.translations)
            path = np.concatenate([local[i] @ m[:3, :3].T + m[:3, 3]
                                   for m in (ob.motion.at(t) for t in np.linspace(0.0, 1.0, 4 * (steps - 1) + 1))])
            low, high = path.min(axis=0), path.max(axis=0)
            boxes[i] = low + CORNERS * (high - low)
    return boxes


Cache = ShadowCache  # the renderer keeps one across frames and hands it to plan()


def plan(snapshot, frame_plan, cache: ShadowCache) -> None:
    """The frame's shadow maps, in slot order, into the plan (lit, the inspector and the depth
    passes read them there)."""
    frame_plan.shadow_maps = plan_maps(snapshot, cache, frame_plan.warnings, frame_plan.changing, frame_plan.samples)
    dithered = [f"'{m.light}'" for m in frame_plan.shadow_maps if m.per_sample]
    if dithered:  # its shadow changes each sample: a later sample must shade every pixel it may fall on
        frame_plan.full_samples.append(f"the shadow map of {', '.join(dithered)} is drawn again each sample")


def plan_maps(snapshot, cache: ShadowCache, warnings: list, changing=frozenset(), samples: int = 1) -> list[ShadowMap]:
    """Decide this frame's shadow maps (at most MAX_SHADOWS), each with its slot and its light: a
    sun's cascades follow the camera (fitted to the receivers it sees), a spot's map its cone;
    `changing`: the objects drawn differently per sample (a map they cast into is drawn per sample, as
    one a dithered caster casts into in a frame of several `samples`)."""
    receivers = [o for o in snapshot.objects if o.values.shadows.receive and o.entry.arrays.triangle_count]
    casters = [o for o in (*snapshot.objects, *snapshot.holdouts, *snapshot.shadow_only)
               if o.values.shadows.cast and o.visible_shadow and o.entry.arrays.triangle_count]
    lights = [light for light in (*snapshot.suns, *snapshot.local_lights) if light.casts_shadow]
    if not receivers or not casters or not lights:
        return []
    if len(lights) > MAX_SHADOWS:
        warnings.append(f"{len(lights)} lights cast shadows: only the first {MAX_SHADOWS} do")
    receiver_boxes = cascades.solid_boxes(world_boxes(receivers))
    caster_boxes = world_boxes(casters)
    receiver_corners = receiver_boxes.reshape(-1, 3)
    settings = snapshot.values.shadows
    caster_key = tuple((o.entry.version, o.model.tobytes(), composition().vertex_state(o),
                        tuple((m.drawn, m.shadow_backface_culling, alpha_casters.key(m)) for m in o.materials))
                  for o in casters)
    view_distance = tuple(float(v) for v in -snapshot.camera.view[2])  # -(view @ p).z
    limit = gpu.capabilities.max_texture_size_get()
    maps = []
    for light in lights[:MAX_SHADOWS]:
        # light linking's blockers (scene/light_linking.py): only they draw into this light's map
        blocking = np.array([i for i, o in enumerate(casters) if light.blockers is None or light.blockers.links(o.uid)],
                            dtype=np.int64)
        if blocking.size == 0:
            continue  # nothing casts this light's shadow: no map, the light reaches everything
        light_boxes = caster_boxes[blocking]
        resolution = light.shadow_resolution or settings.resolution
        is_sun = hasattr(light, "direction_to_light")  # a SunLight
        if is_sun:
            # an orthographic view has no perspective to spend texels on: one map fitted to it is best
            count = int(settings.cascades[0]) if SUN_FIT == "VIEW" and not snapshot.camera.is_orthographic else 1
            # the cascades share the map: 2 take half of it each, 3-4 a quarter (its memory and fill stay)
            resolution = min(resolution, limit) // (2 if count > 1 else 1)
            depends_on = b"".join((snapshot.camera.view.tobytes(), snapshot.camera.projection.tobytes(),
                                   receiver_boxes.tobytes(), light_boxes.tobytes(),
                                   np.asarray(light.direction_to_light, dtype=np.float64).tobytes(),
                                   repr((resolution, settings.cascades, settings.filter,
                                         settings.bias, SUN_FIT, cascades.SNAP)).encode()))
            fits = cache.fit((snapshot.scene_uid, light.uid), depends_on,
                             lambda: fit_sun(light, snapshot, receiver_boxes, light_boxes, resolution))
            if not fits:
                continue  # the camera sees nothing that receives: no map needed
            light_view = sun_view(light.direction_to_light)
            local = light_boxes @ light_view[:3, :3].T + light_view[:3, 3]
            low, high = local[..., :2].min(axis=1), local[..., :2].max(axis=1)
            members = [blocking[np.all((high >= c.rect[:2]) & (low <= c.rect[2:]), axis=1)] for c in fits]
        elif light.kind in ("POINT", "AREA"):  # an area light: the six faces from its centre
            # six faces share the map, 3 x 2: half the Shadow Map resolution each (a spot's memory x 1.5)
            resolution = min(resolution // 2, limit // point_faces.COLUMNS)
            fits = point_faces.point_faces(light, np.concatenate([receiver_corners, light_boxes.reshape(-1, 3)]),
                                           resolution, _perspective)
            members = [blocking] * point_faces.FACES
        else:
            matrix, near, far, texel_span = fit_spot(light, receiver_corners, light_boxes.reshape(-1, 3))
            fits = [cascades.CascadeFit(index=0, view_projection=matrix, near=near, far=far, world_size=texel_span,
                                        texel_world=texel_span / resolution, start=0.0, end=NO_SPLIT, blend=0.0,
                                        rect=(), projection=np.eye(4))]  # one map: read through view_projection
            members = [blocking]
        if not all(np.isfinite(c.view_projection).all() for c in fits):
            warnings.append(f"light '{light.name}': its shadow could not be fitted and is skipped")
            continue
        slot = len(maps)
        key = (resolution, tuple(c.view_projection.round(9).tobytes() for c in fits),
               tuple(m.tobytes() for m in members), caster_key)
        per_sample = any(casters[i].index in changing or (samples > 1 and any(map(alpha_casters.dithered,
                                                                                  casters[i].materials)))
                         for m in members for i in m)
        if per_sample:
            key += (object(),)  # it ends holding the last sample's casters or dither: never reused
        shadow = ShadowMap(light=light.name, slot=slot, perspective=not is_sun, resolution=resolution, cascades=fits,
                           bias=settings.bias, filter_code=FILTER_CODES[settings.filter], key=key,
                           casters=tuple(tuple(casters[i] for i in m) for m in members), is_sun=is_sun,
                           is_point=not is_sun and light.kind in ("POINT", "AREA"),
                           light_view=sun_view(light.direction_to_light) if is_sun else np.eye(4), source=light,
                           view_distance=view_distance, per_sample=per_sample,
                           light_vector=tuple(float(v) for v in (light.direction_to_light if is_sun
                                                                 else light.position)[:3]))
        shadow.light_size = softness.light_size(light)
        shadow.soft = softness.reaches_past(shadow.light_size, fits, not is_sun, FILTER_RADIUS[settings.filter],
                                            resolution)
        shadow.texture, shadow.needs_render = cache.texture((snapshot.scene_uid, light.uid, slot), key, shadow.size,
                                                             light.name)
        maps.append(shadow)
    return maps


def linear_depth_reference(window_depth, near, far, perspective: bool) -> np.ndarray:
    """float64 mirror of shadow_lib.glsl's shadow_linear_depth: window depth -> distance from the light."""
    window_depth, near, far = (np.asarray(v, dtype=np.float64) for v in (window_depth, near, far))
    if not perspective:
        return near + window_depth * (far - near)
    return near * far / np.maximum((1.0 - window_depth) * far + window_depth * near, 1e-30)


def shadow_target(shadow: ShadowMap) -> str:
    """The frame-graph target of a shadow map (passes that read it name it so)."""
    return f"shadow_map:{shadow.light}"


def passes(snapshot, plan, graph) -> list[RenderPass]:
    """A depth pass per map that must be re-rendered; every map is offered to the frame."""
    result = []
    for shadow in plan.shadow_maps:
        name = shadow_target(shadow)
        graph.provide(name, shadow.texture, TargetSpec(DEPTH_FORMAT))
        if shadow.needs_render:
            result.append(RenderPass(f"shadow_depth:{shadow.light}", lambda ctx, s=shadow: draw_depth(ctx, s),
                                     writes=(name,),  # the camera's jitter moves no light; the shutter may move a caster
                                     stage=SAMPLE if shadow.per_sample else FRAME))
    return result


def _bind_plain(shader, matrix):
    shader.bind()
    shader.uniform_float("light_view_projection", matrix)
    return shader


def draw_depth(ctx: FrameContext, shadow: ShadowMap) -> None:
    """Every cascade into its tile of the map (the viewport picks the tile; clipping keeps each
    cascade inside it), each drawing only the casters that reach it; a sun's cascades are timed."""
    shader = ctx.shaders.get("shadow_depth")
    sample = ctx.sample.index if ctx.sample is not None else 0
    fb = gpu.types.GPUFrameBuffer(depth_slot=shadow.texture)
    width, height = shadow.size
    shadow.cascade_ms = []
    with fb.bind():
        set_pass_state(fb, width, height, depth_test="LESS_EQUAL", depth_write=True)
        fb.clear(depth=1.0)
        for cascade in shadow.cascades:
            start = time.perf_counter()
            x, y = shadow.tile_origin(cascade.index)
            gpu.state.viewport_set(x, y, shadow.resolution, shadow.resolution)
            matrix = cascade.view_projection.T.ravel().tolist()
            drawn_with, bound = _bind_plain(shader, matrix), None  # bound: the look whose alpha is set
            # one mesh's instances with one set of materials: one draw per material (draw/instancing.py)
            for run in instancing.runs(shadow.casters[cascade.index], key=lambda o: id(o.materials)):
                ob = run[0]
                for material, batch in mesh_buffers(ctx.meshes, ob.entry, ob.name).triangle_batches.items():
                    look = ob.material(material)
                    if not look.drawn:  # a volume casts no surface shadow
                        continue
                    wanted = look if alpha_casters.casts_alpha(look) else None
                    if wanted is not bound:  # only a material with alpha pays for the UVs and the image
                        drawn_with = _bind_plain(shader, matrix) if wanted is None else \
                            alpha_casters.bind(ctx, look, matrix, sample)
                        bound = wanted
                    instancing.bind(ctx, drawn_with, run)
                    # Backface Culling > Shadow: faces turned away from the light cast nothing
                    gpu.state.face_culling_set(("FRONT" if ob.mirrored else "BACK") if look.shadow_backface_culling
                                               else "NONE")
                    instancing.draw(ctx, drawn_with, batch, run, len(ob.entry.arrays.triangles_by_material[material]))
                gpu.state.face_culling_set("NONE")
            if shadow.is_sun:
                fb.read_depth(x, y, 1, 1)  # sync: the cascade's own cost
                shadow.cascade_ms.append((time.perf_counter() - start) * 1000.0)
