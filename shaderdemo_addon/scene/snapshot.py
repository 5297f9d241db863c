"""Scene snapshot: the plain data one frame needs, pulled from an evaluated depsgraph; frozen once
build_snapshot returns it (what the frame computes from it is render/frame_plan.py's FramePlan)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np

from . import boundary, light_units
from .mesh_cache import CacheEntry, MeshCache, MeshSource
from ..core.glsl_source import glsl_define, glsl_enum

CURVE_LIKE_TYPES = {"CURVE", "SURFACE", "FONT", "META"}
DEFAULT_BASE_COLOR = (0.8, 0.8, 0.8, 1.0)  # Blender's default material colour


@dataclass(frozen=True)
class CameraView:
    view: np.ndarray  # 4x4 world -> view
    projection: np.ndarray  # 4x4 view -> clip
    position: np.ndarray  # world-space eye position
    width: int
    height: int

    @property
    def view_projection(self) -> np.ndarray:
        return self.projection @ self.view

    @property
    def is_orthographic(self) -> bool:
        return abs(self.projection[3, 3] - 1.0) < 1e-9 and abs(self.projection[3, 2]) < 1e-9

    @property
    def towards_viewer(self) -> np.ndarray:
        """World direction from the scene towards the eye (the view's +Z), for orthographic views."""
        z = np.linalg.inv(self.view)[:3, 2]
        return z / max(np.linalg.norm(z), 1e-30)


@dataclass(frozen=True, eq=False)
class SunLight:
    name: str
    direction_to_light: np.ndarray  # unit, world space
    color: np.ndarray  # rgb: colour x strength (/ pi in Blender light units)
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))  # where its widget is drawn
    casts_shadow: bool = False  # Blender's use_shadow
    shadow_resolution: int = 0  # per-light override, 0: the scene's
    uid: int = 0  # the light object's session_uid: what its cached shadow map is keyed by


# Radiant intensity per watt of a spot or point light, with the diffuse 1/pi folded in:
# Blender's (Cycles/EEVEE) convention, so 1000 W at 5 m gives about 1 on a white surface.
INTENSITY_PER_WATT = 1.0 / (4.0 * np.pi**2)
FALLOFF_CODES = glsl_enum("LIGHT_FALLOFF", {"ORIGINAL": 0, "INVERSE_SQUARE": 1})  # GLSL: LIGHT_FALLOFF_ORIGINAL, ...
POINT_LIGHT_CONE = 3.0  # a 1 - cos(half angle) above 2: the cone never closes
MAX_SCREEN_OUTLINES = glsl_define("outline_palette.glsl", "MAX_SCREEN_OUTLINES")  # palette slots


@dataclass(frozen=True, eq=False)
class LocalLight:
    """A SPOT or POINT light in the form the shader and the float64 reference use."""

    name: str
    kind: str  # 'SPOT' or 'POINT'
    position: np.ndarray
    axis: np.ndarray  # unit aim: the light's -Z
    color: np.ndarray  # rgb: colour x energy x INTENSITY_PER_WATT
    radius: float  # inverse-square never divides by less than radius^2
    one_minus_cos_half: float  # 1 - cos(spot_size / 2); POINT_LIGHT_CONE for points
    blend_width: float  # one_minus_cos_half x spot_blend; 0 = hard edge
    range: float  # cutoff_distance when use_custom_distance, else -1 (none)
    falloff: str  # 'ORIGINAL' (1 - smoothstep(0, range, d)) or 'INVERSE_SQUARE'
    specular_strength: float
    specular_hardness: float
    target: np.ndarray | None = None  # position of a Track To / Damped Track target, for the widget
    spot_size: float = 0.0  # full cone angle, radians
    casts_shadow: bool = False
    shadow_resolution: int = 0
    uid: int = 0

    @property
    def falloff_code(self) -> int:
        return FALLOFF_CODES[self.falloff]


@dataclass(frozen=True)
class MaterialLook:
    base_color: tuple  # RGBA, linear
    image: object | None  # bpy.types.Image feeding Base Color, or None


@dataclass(frozen=True, eq=False)
class DrawObject:
    name: str
    key: tuple
    entry: CacheEntry
    model: np.ndarray  # 4x4 object -> world
    normal_matrix: np.ndarray  # 4x4 whose 3x3 is the cofactor matrix of the model's 3x3
    materials: list[MaterialLook]
    shading_model: str  # 'LIT' or 'UNLIT'
    wave: np.ndarray  # (height, k, phase, mode); height 0: no wave
    settings: object = None  # boundary.Values: its shading model and each effect's frozen record
    index: int = 0  # position in snapshot.objects: the frame's per-object uniform block

    @property
    def waves(self) -> bool:
        return self.wave[0] != 0.0

    def world_bounds(self) -> np.ndarray:
        """(8, 3) world corners of the object-space bounds, widened by the wave's height in Z
        (anything that moves vertices in a shader must widen the bounds used for fitting)."""
        low, high = self.entry.arrays.bounds.astype(np.float64)
        reach = abs(self.wave[0])
        low, high = low - [0.0, 0.0, reach], high + [0.0, 0.0, reach]
        corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                            for z in (low[2], high[2])])
        return corners @ self.model[:3, :3].T + self.model[:3, 3]

    def material(self, index: int) -> MaterialLook:
        if not self.materials:
            return MaterialLook(DEFAULT_BASE_COLOR, None)
        return self.materials[min(max(index, 0), len(self.materials) - 1)]


@dataclass(frozen=True)
class BlurSettings:
    downscale: int  # 1, 2 or 4
    taps: int
    sigma: float  # full-resolution pixels
    linear_sampling: bool
    strength: float


@dataclass(frozen=True)
class FrameSettings:
    ambient: np.ndarray
    saturate: bool
    background: tuple  # RGBA
    show_wireframe: bool
    wireframe_color: tuple
    target_format: str
    triangle_budget: int
    wave_clock: str
    show_widgets: bool  # light widgets in this frame (viewport setting or "widgets in render")
    inspect_stage: str = "FINAL"
    shadow_resolution: int = 2048
    shadow_filter: str = "PCF3"
    shadow_bias: tuple = (1.0, 1.0, 1.0)  # constant, slope-scaled, normal offset, in shadow-map texels
    shadow_cascades: tuple = (1, 0.75, 0.1, 0.0)  # a sun's cascades: count, split lambda, blend, max distance
    inspect_shadow_map: int = 0  # which map the Shadow Map stage shows
    blur: BlurSettings | None = None  # None: no blur passes this frame
    light_units: str = "ORIGINAL"  # light_units.py: 'BLENDER' (EEVEE's) or 'ORIGINAL' (the demo program's)
    notes: tuple = ()  # warnings about the settings (a World that is not one colour)


@dataclass(frozen=True, eq=False)
class SceneSnapshot:
    camera: CameraView
    settings: FrameSettings
    scene_uid: int = 0  # session_uid of the scene drawn
    objects: list[DrawObject] = field(default_factory=list)
    suns: list[SunLight] = field(default_factory=list)
    local_lights: list[LocalLight] = field(default_factory=list)
    skipped: list[dict] = field(default_factory=list)  # {"object": name, "reason": text}
    warnings: list[str] = field(default_factory=list)
    report: boundary.Report = field(default_factory=boundary.Report)  # values the boundary replaced

    @cached_property
    def outline_ids(self) -> dict[int, int]:
        """Object index -> 1-based palette slot, for objects with a screen-space outline."""
        ids = {}
        for ob in self.objects:
            settings = ob.settings
            if settings is not None and settings.outline.enabled and settings.outline.mode == "SCREEN":
                ids[ob.index] = min(len(ids) + 1, MAX_SCREEN_OUTLINES)
        return ids

    @property
    def needs_normals(self) -> bool:
        return bool(self.outline_ids) or self.settings.inspect_stage == "NORMALS"

    @property
    def needs_light(self) -> bool:
        return self.settings.inspect_stage == "LIGHT_INTENSITY"


def normal_matrix(model: np.ndarray) -> np.ndarray:
    """Cofactor matrix of the model's 3x3: det x inverse-transpose, defined even when singular.

    Its sign follows det, so on mirrored objects (det < 0) the normal flips once here and
    once more by the two-sided flip on gl_FrontFacing: the result faces the right way.
    Written out with floats: numpy's cross product costs ~25 us a call, this ~2 us.
    """
    (a, b, c), (d, e, f), (g, h, i) = (row[:3] for row in np.asarray(model, dtype=np.float64).tolist()[:3])
    out = np.eye(4)
    out[:3, :3] = ((e * i - f * h, f * g - d * i, d * h - e * g),
                   (c * h - b * i, a * i - c * g, b * g - a * h),
                   (b * f - c * e, c * d - a * f, a * e - b * d))
    return out


def camera_view_from_object(depsgraph, camera_eval, width: int, height: int) -> CameraView:
    render = depsgraph.scene_eval.render
    boundary.camera_values(camera_eval, render)  # UserError for a camera that cannot make an image
    projection = camera_eval.calc_matrix_camera(
        depsgraph, x=width, y=height, scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y
    )
    world = np.array(camera_eval.matrix_world, dtype=np.float64)
    view = CameraView(
        view=np.linalg.inv(world), projection=np.array(projection, dtype=np.float64),
        position=world[:3, 3].copy(), width=width, height=height,
    )
    boundary.check_view(view.view, view.projection, f"camera '{camera_eval.name}'")
    return view


def material_look(material, report: boundary.Report | None = None) -> MaterialLook:
    """Viewport display colour x the image of an Image Texture feeding a Base Color input."""
    if material is None:
        return MaterialLook(DEFAULT_BASE_COLOR, None)
    image = None
    tree = material.node_tree
    if tree is not None:
        for node in tree.nodes:
            socket = node.inputs.get("Base Color") if hasattr(node, "inputs") else None
            if socket is None or not socket.is_linked:
                continue
            source = socket.links[0].from_node
            if source.type == "TEX_IMAGE" and source.image is not None:
                image = source.image
                break
    return MaterialLook(boundary.material_color(material, report or boundary.Report()), image)


def owned_by(effects, owner: str) -> list:
    """(effect, Settings) of the effects (the registry, effects/__init__.py) with settings on `owner`."""
    return [(effect, effect.settings[owner]) for effect in effects if owner in effect.settings]


def frame_settings(scene, effects, purpose: str = "RENDER", report: boundary.Report | None = None) -> FrameSettings:
    report = report or boundary.Report()
    props = boundary.scene_settings(scene, report)
    fx = boundary.settings_values(scene.shaderdemo, None, f"scene '{scene.name}'", report, owned_by(effects, "Scene"))
    units = light_units.scene_light_units(scene, props.light_units)
    notes = ()
    world = scene.world
    if units == light_units.BLENDER:  # the World as EEVEE lights and shows it; HDR
        color, note = light_units.world_color(world, lambda w: boundary.world_color(w, report))
        color = boundary.computed_color(color, f"world '{world.name}'" if world is not None else "world",
                                        "Background colour x strength", report)
        ambient, saturate, notes = color, False, (note,) if note else ()
        world_background = (*color, 1.0)
    else:
        ambient, saturate = np.array(props.ambient_color, dtype=np.float64), props.saturate
        world_background = (*boundary.world_color(world, report), 1.0) if world is not None else None
    if props.use_background_override or world_background is None:
        background = tuple(props.background_color)
    else:
        background = world_background
    if boundary.render_settings(scene, report).film_transparent:
        background = (0.0, 0.0, 0.0, 0.0)  # premultiplied, as Blender's Render Result is
    return FrameSettings(
        ambient=ambient,
        saturate=saturate,
        background=background,
        show_wireframe=fx.wireframe.enabled,
        wireframe_color=tuple(fx.wireframe.color),
        target_format=props.target_format,
        triangle_budget=fx.tessellation.triangle_budget,
        wave_clock=fx.wave.clock,
        show_widgets=fx.widgets.in_render if purpose == "RENDER" else fx.widgets.enabled,
        inspect_stage=fx.inspector.stage,
        shadow_resolution=int(fx.shadows.resolution), shadow_filter=fx.shadows.filter,
        shadow_bias=(float(fx.shadows.bias_constant), float(fx.shadows.bias_slope),
                     float(fx.shadows.normal_offset)),
        shadow_cascades=(int(fx.shadows.cascade_count), float(fx.shadows.cascade_lambda),
                         float(fx.shadows.cascade_blend), float(fx.shadows.max_distance)),
        inspect_shadow_map=int(fx.inspector.shadow_map) - 1,
        blur=BlurSettings(int(fx.blur.downscale), int(fx.blur.taps), float(fx.blur.sigma),
                          fx.blur.linear_sampling, float(fx.blur.strength)) if fx.blur.enabled else None,
        light_units=units, notes=notes,
    )


# Modifiers whose result cannot differ between the viewport and a render when shown in both:
# an object with only these shares one cached mesh between F12 and the viewport.
MODE_INDEPENDENT_MODIFIERS = frozenset({
    "ARMATURE", "ARRAY", "BEVEL", "BOOLEAN", "CAST", "CORRECTIVE_SMOOTH", "CURVE", "DATA_TRANSFER", "DECIMATE",
    "DISPLACE", "EDGE_SPLIT", "HOOK", "LAPLACIANSMOOTH", "LATTICE", "MASK", "MESH_DEFORM", "MIRROR",
    "NORMAL_EDIT", "SCREW", "SHRINKWRAP", "SIMPLE_DEFORM", "SMOOTH", "SOLIDIFY", "SURFACE_DEFORM",
    "TRIANGULATE", "UV_PROJECT", "UV_WARP", "WARP", "WAVE", "WEIGHTED_NORMAL", "WELD", "WIREFRAME",
})


def cache_mode(original, mode: str) -> str:
    """"ANY" when the object's evaluated mesh is the same in viewport and render depsgraphs."""
    if original.type != "MESH":
        return mode  # curves and text have separate viewport and render resolutions
    for modifier in original.modifiers:
        if modifier.type not in MODE_INDEPENDENT_MODIFIERS or modifier.show_viewport != modifier.show_render:
            return mode
    return "ANY"


class MeshSources:
    """Names the evaluated meshes of one depsgraph walk (see mesh_cache's docstring)."""

    def __init__(self, depsgraph) -> None:
        scene = depsgraph.scene_eval
        self.mode = depsgraph.mode
        self.frame = (scene.frame_current, scene.frame_subframe)
        self.scene = scene.original.session_uid
        self._indices: dict[int, dict[int, int]] = {}  # object -> {evaluated mesh pointer: index}
        self._modes: dict[int, str] = {}

    def source(self, ob, original) -> MeshSource:
        uid = original.session_uid
        meshes = self._indices.setdefault(uid, {})
        data = ob.data
        index = meshes.setdefault(data.as_pointer() if data is not None else 0, len(meshes))
        mode = self._modes.get(uid)
        if mode is None:
            mode = self._modes[uid] = cache_mode(original, self.mode)
        data_uid = original.data.session_uid if original.data is not None else 0
        name = original.name if index == 0 else f"{original.name} [instance geometry {index}]"
        return MeshSource(key=(mode, uid, index), depends_on=(uid, data_uid), frame=self.frame, scene=self.scene,
                          name=name)


def build_snapshot(depsgraph, camera: CameraView, mesh_cache: MeshCache, purpose: str, effects,
                   interactive: bool = False) -> SceneSnapshot:
    """Walk the evaluated depsgraph once: drawable objects (cached meshes), suns, settings.

    purpose 'RENDER' honours hide_render (F12, render_image); 'VIEWPORT' honours viewport hiding.
    Waves follow the free-running clock only in an interactive viewport redraw. `effects` is the
    registry: each effect's settings are read (through the boundary) and frozen for the frame.
    """
    scene = depsgraph.scene_eval
    report = boundary.Report()  # every value read from Blender goes through the boundary
    wave = {effect.name: effect for effect in effects}["wave"].code  # the objects' vertex-stage waves
    readers = ObjectReaders(owned_by(effects, "Object"), owned_by(effects, "Light"), wave)
    snapshot = SceneSnapshot(camera=camera, settings=frame_settings(scene, effects, purpose, report),
                             scene_uid=scene.original.session_uid, warnings=report.warnings, report=report)
    snapshot.warnings.extend(snapshot.settings.notes)
    sources = MeshSources(depsgraph)
    free_clock = interactive and snapshot.settings.wave_clock == "FREE"
    seconds = wave.free_time() if free_clock else boundary.scene_seconds(scene, report)
    # A curve or text object appears twice: as itself and as an instance of its evaluated
    # mesh. Draw the mesh instance; fall back to to_mesh() for curve types without one.
    curve_like, meshed, instancers = [], set(), set()
    for instance in depsgraph.object_instances:
        ob = instance.object
        original = ob.original
        if not _visible(original, instance, purpose, depsgraph.view_layer):
            continue
        if instance.is_instance:
            instancers.add(instance.parent.original.name)
        if ob.type == "LIGHT":
            _add_light(snapshot, ob, np.array(instance.matrix_world, dtype=np.float64), depsgraph, readers)
        elif ob.type == "MESH":
            if instance.is_instance and instance.instance_object.type in CURVE_LIKE_TYPES:
                meshed.add(instance.instance_object.original.name)
            settings = (original if instance.is_instance else ob).shaderdemo
            _add_object(snapshot, ob, original, np.array(instance.matrix_world, dtype=np.float64),
                        mesh_cache, sources.source(ob, original), settings, seconds, readers)
        elif ob.type in CURVE_LIKE_TYPES and not instance.is_instance:
            curve_like.append((ob, original, np.array(instance.matrix_world, dtype=np.float64)))
    for ob, original, matrix in curve_like:
        if original.name not in meshed:
            _add_object(snapshot, ob, original, matrix, mesh_cache, sources.source(ob, original), ob.shaderdemo,
                        seconds, readers)
    # A Geometry Nodes object whose output is only instances has an empty mesh of its own: not worth a note.
    snapshot.skipped[:] = [s for s in snapshot.skipped if not (s["object"] in instancers and s["reason"] == NO_GEOMETRY)]
    apply_tessellation(snapshot, mesh_cache)
    return snapshot


def apply_tessellation(snapshot: SceneSnapshot, mesh_cache: MeshCache) -> None:
    """Swap in the subdivided mesh of every object that asks, within the scene's triangle budget:
    a request over it is scaled down (factors x sqrt(budget / request)) with a warning."""
    from .tessellation import triangles_per_input

    wanted = [o for o in snapshot.objects if o.settings is not None and o.settings.tessellation.enabled
              and o.entry.arrays.triangle_count]
    if not wanted:
        return
    plain = sum(o.entry.arrays.triangle_count for o in snapshot.objects if o not in wanted)
    budget = max(snapshot.settings.triangle_budget - plain, len(wanted))
    factors = {o.index: [o.settings.tessellation.edge_factor, o.settings.tessellation.inside_factor] for o in wanted}

    def requested() -> int:
        return sum(o.entry.arrays.triangle_count * triangles_per_input(*factors[o.index], o.settings.tessellation.partitioning)
                   for o in wanted)

    asked = requested()
    while requested() > budget and any(max(f) > 1.0 for f in factors.values()):
        scale = max(math.sqrt(budget / requested()), 0.5) * 0.999
        for f in factors.values():
            f[0], f[1] = max(1.0, f[0] * scale), max(1.0, f[1] * scale)
    if asked > budget:
        snapshot.warnings.append(f"tessellation asked for {asked:,} triangles, over the budget of "
                                 f"{snapshot.settings.triangle_budget:,}: factors scaled down to {requested():,}")
    for ob in wanted:
        settings = (float(factors[ob.index][0]), float(factors[ob.index][1]), ob.settings.tessellation.partitioning,
                    ob.settings.tessellation.surface)
        snapshot.objects[ob.index] = replace(ob, entry=mesh_cache.tessellated(ob.entry, settings, ob.name))



def _visible(original, instance, purpose: str, view_layer) -> bool:
    if instance.is_instance:
        return True  # the instancer decides, and it is visible or we would not see its instances
    if purpose == "RENDER":
        return not original.hide_render
    return original.visible_get(view_layer=view_layer)


@dataclass(frozen=True)
class ObjectReaders:
    """What reads objects and lights: the effects' settings on them and the wave's uniform."""

    object_settings: list  # (effect, Settings) pairs
    light_settings: list
    wave: object  # effects/wave: wave_uniform(object values, seconds), free_time()


def _add_light(snapshot: SceneSnapshot, ob, world: np.ndarray, depsgraph, readers: ObjectReaders) -> None:
    light = boundary.light_values(ob, snapshot.report, readers.light_settings)  # its values checked; None: not usable
    if light is None:
        return
    if light.type not in {"SUN", "SPOT", "POINT"}:
        snapshot.warnings.append(f"light '{ob.name}' is an {light.type.lower()} light, which Shader Demo ignores")
        return
    z_axis = world[:3, 2]  # a light shines along its -Z axis
    length = np.linalg.norm(z_axis)
    if not np.isfinite(world).all() or length < 1e-12:
        snapshot.warnings.append(f"light '{ob.name}' has a degenerate transform and was ignored")
        return
    color = np.array(light.color, dtype=np.float64) * light.energy
    units = snapshot.settings.light_units
    if light.type == "SUN":
        snapshot.suns.append(SunLight(ob.name, z_axis / length, color * light_units.SUN_SCALE[units],
                                      world[:3, 3].copy(),
                                      casts_shadow=bool(light.use_shadow),
                                      shadow_resolution=int(light.shaderdemo.shadows.resolution),
                                      uid=ob.original.session_uid))
        return
    settings = light.shaderdemo
    spot = light.type == "SPOT"
    half_angle = light.spot_size / 2.0 if spot else np.pi
    one_minus_cos_half = 2.0 * np.sin(half_angle / 2.0) ** 2 if spot else POINT_LIGHT_CONE
    snapshot.local_lights.append(LocalLight(
        name=ob.name, kind=light.type, position=world[:3, 3].copy(), axis=-z_axis / length,
        color=color * INTENSITY_PER_WATT, radius=max(float(light.shadow_soft_size), 1e-3),
        one_minus_cos_half=one_minus_cos_half, blend_width=one_minus_cos_half * light.spot_blend if spot else 0.0,
        range=float(light.cutoff_distance) if light.use_custom_distance else -1.0,
        falloff=light_units.light_falloff(settings.local_lights, units),
        specular_strength=float(settings.local_lights.specular_strength) if settings.local_lights.use_specular else 0.0,
        specular_hardness=float(settings.local_lights.specular_hardness),
        target=_track_target(ob.original, depsgraph), spot_size=float(light.spot_size) if spot else 2 * np.pi,
        casts_shadow=bool(light.use_shadow) and spot, shadow_resolution=int(settings.shadows.resolution),
        uid=ob.original.session_uid,
    ))


def _track_target(original, depsgraph) -> np.ndarray | None:
    """World position of the object a Track To / Damped Track / Locked Track constraint aims at."""
    for constraint in original.constraints:
        if constraint.type in {"TRACK_TO", "DAMPED_TRACK", "LOCKED_TRACK"} and constraint.target is not None \
                and constraint.enabled:
            target = constraint.target.evaluated_get(depsgraph)
            return np.array(target.matrix_world.translation, dtype=np.float64)
    return None


NO_GEOMETRY = "no faces or edges"


def _add_object(snapshot, ob, original, model: np.ndarray, mesh_cache: MeshCache, source: MeshSource,
                settings, seconds: float, readers: ObjectReaders) -> None:
    settings = boundary.object_settings(settings, original.name, snapshot.report, readers.object_settings)
    entry = mesh_cache.arrays_for(source, ob)
    if entry is None:
        snapshot.skipped.append({"object": original.name, "reason": "no mesh"})
        return
    arrays = entry.arrays
    if arrays.dropped_triangles:
        snapshot.skipped.append({"object": original.name,
                                 "reason": f"{arrays.dropped_triangles} triangles with NaN/Inf coordinates not drawn"})
    if arrays.triangle_count == 0 and len(arrays.edges) == 0:
        snapshot.skipped.append({"object": original.name, "reason": NO_GEOMETRY})
        return
    if arrays.triangle_count == 0:
        snapshot.skipped.append({"object": original.name, "reason": "no faces (edges shown in wireframe only)"})
    if not np.isfinite(model).all():
        snapshot.skipped.append({"object": original.name, "reason": "transform is not finite"})
        return
    materials = [material_look(slot.material, snapshot.report) for slot in ob.material_slots]
    snapshot.objects.append(DrawObject(
        name=original.name, key=source.key, entry=entry, model=model, normal_matrix=normal_matrix(model),
        materials=materials, shading_model=settings.shading_model, wave=readers.wave.wave_uniform(settings, seconds),
        settings=settings, index=len(snapshot.objects),
    ))
