"""Scene snapshot: the plain data one frame needs, pulled from an evaluated depsgraph; frozen once
build_snapshot returns it (what the frame computes from it is render/frame_plan.py's FramePlan).

"Settings" are what a user sets and the .blend saves; "values" are what a frame reads of them, checked
at the boundary and frozen. The frame's values are its own (light units, ambient, background,
precision) and each scene effect's frame values, from the registry: `snapshot.values.blur.sigma`. An
object's are its own and each object effect's frozen record: `ob.values.outline.width`."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from . import boundary, light_linking, light_reach, light_units, motion, world_nodes
from .camera import CameraView
from .lights import LocalLight, SunLight, add_light
from .materials import DEFAULT_BASE_COLOR, DEFAULT_LOOK, MaterialLook, material_look
from .principled import original_units_warning
from .mesh_cache import CacheEntry, MeshCache
from .mesh_sources import MeshSources
from .point_clouds import point_cloud_arrays
from .unsupported import (LIGHT_PROBES, NOT_DRAWN_TYPES, frame_notes, hair_notes, layer_world,
                          volume_note)
from .render_passes import NO_PASSES, PassRequest, pass_request
from .tangents import read_tangents
from .visibility import DRAW, HIDDEN, HOLDOUT, LayerVisibility, casts_shadow

CURVE_LIKE_TYPES = {"CURVE", "SURFACE", "FONT", "META"}


@dataclass(frozen=True, eq=False)
class DrawObject:
    name: str
    key: tuple
    entry: CacheEntry
    model: np.ndarray  # 4x4 object -> world
    normal_matrix: np.ndarray  # 4x4 whose 3x3 is the cofactor matrix of the model's 3x3
    materials: list[MaterialLook]
    shading_model: str  # 'LIT' or 'UNLIT'
    values: object = None  # boundary.OwnerValues: its shading model and each object effect's frozen record
    index: int = 0  # the frame's per-object uniform block: snapshot.objects, then holdouts, then shadow_only
    camera: str = DRAW  # scene/visibility.py: DRAW, HOLDOUT or HIDDEN (from the camera; still casts shadows)
    visible_shadow: bool = True  # Ray Visibility > Shadow
    pass_index: int = 0  # Object > Relations > Pass Index (the IndexOB pass)
    light_group: str = ""  # Object > Shading > Light Group: where its emission goes (Combined_<group>)
    # what effects' prepare_objects hooks computed for it this frame, by effect name (the wave's uniform)
    state: dict = field(default_factory=dict)
    # how far the vertex slot's fillers may move its vertices, per object-space axis (the wave's height in Z)
    vertex_reach: tuple = (0.0, 0.0, 0.0)
    uid: int = 0  # the original object's session_uid (an instance's: the object it instances): light linking's key
    # the frame's lights that light it (light linking's receivers): bit i of (suns, spot and point lights)
    light_masks: tuple = (light_linking.ALL, light_linking.ALL, light_linking.ALL)  # suns, spot/point, area lights
    # motion blur (scene/motion.py): its transform across the shutter (None: it stays at `model`), its
    # motion steps (ob.cycles.motion_steps; 0: motion blur is off for it, ob.cycles.use_motion_blur) and
    # what it is at every time of the frame (motion.instance_key, () when the frame has no motion blur)
    motion: object = None
    motion_blur: int = 1
    instance: tuple = ()

    def world_bounds(self) -> np.ndarray:
        """(8, 3) world corners of the object-space bounds, widened by vertex_reach (anything that
        moves vertices in a shader must widen the bounds used for fitting)."""
        low, high = self.entry.arrays.bounds.astype(np.float64)
        reach = np.asarray(self.vertex_reach, dtype=np.float64)
        low, high = low - reach, high + reach
        corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1])
                            for z in (low[2], high[2])])
        return corners @ self.model[:3, :3].T + self.model[:3, 3]

    @property
    def mirrored(self) -> bool:
        """A negative scale (its model's 3x3 determinant below 0): its faces' winding is reversed on screen."""
        return float(np.linalg.det(self.model[:3, :3])) < 0.0

    def material(self, index: int) -> MaterialLook:
        if not self.materials:
            return MaterialLook(DEFAULT_BASE_COLOR, None)
        return self.materials[min(max(index, 0), len(self.materials) - 1)]


@dataclass(frozen=True)
class FrameValues:
    """The frame's own values, and each scene effect's frame values by its name (`values.blur`:
    effects/<name>'s frame_values of its frozen record, or the record itself)."""

    ambient: np.ndarray
    saturate: bool
    background: tuple  # RGBA
    target_format: str
    purpose: str  # 'RENDER' (F12, render_image) or 'VIEWPORT'
    effects: boundary.OwnerValues  # effect name -> its frame values
    light_units: str = "ORIGINAL"  # light_units.py: 'BLENDER' (EEVEE's) or 'ORIGINAL' (the demo program's)
    notes: tuple = ()  # warnings about the settings (a World that is not one colour)
    filter_size: float = 1.5  # Scene.render.filter_size: the film filter's radius in pixels (effects/sampling)
    light_threshold: float = 0.01  # scene.eevee.light_threshold: where a light without a distance ends (light_reach.py)
    passes: PassRequest = NO_PASSES  # the render passes the view layer asks for (none in the viewport)
    environment: tuple = (0.0, 0.0, 0.0, 1.0)  # the background before a transparent film (the Env pass)
    world_light_group: str = ""  # the World's Light Group: the ambient's and the background's
    world_source: object = None  # scene/world_nodes.py WorldSource: a World that is not one colour (Blender units)
    world_background: bool = False  # the background is the World's (no override, not a transparent film)

    def __getattr__(self, name: str):
        """An effect's frame values: `values.blur`, `values.fog`."""
        return getattr(object.__getattribute__(self, "effects"), name)


@dataclass(frozen=True, eq=False)
class SceneSnapshot:
    camera: CameraView
    values: FrameValues
    scene_uid: int = 0  # session_uid of the scene drawn
    seconds: float = 0.0  # the scene's time (frame / fps), through the boundary
    interactive: bool = False  # a viewport redraw (the wave's free-running clock may drive it)
    objects: list[DrawObject] = field(default_factory=list)  # what the camera draws
    holdouts: list[DrawObject] = field(default_factory=list)  # drawn as holes (alpha 0), occluding
    shadow_only: list[DrawObject] = field(default_factory=list)  # hidden from the camera, casting shadows
    suns: list[SunLight] = field(default_factory=list)
    local_lights: list[LocalLight] = field(default_factory=list)
    skipped: list[dict] = field(default_factory=list)  # {"object": name, "reason": text}
    warnings: list[str] = field(default_factory=list)
    report: boundary.Report = field(default_factory=boundary.Report)  # values the boundary replaced
    motion: object = None  # scene/motion.py FrameMotion: the shutter and the camera's motion (None: no blur)


@dataclass(frozen=True)
class ObjectFrame:
    """What an effect's prepare_objects hook may use besides the objects (effects/base.py HOOKS)."""

    values: FrameValues
    seconds: float
    interactive: bool
    meshes: MeshCache
    warnings: list  # the snapshot's: a hook's warnings go to the frame's stats
    report: boundary.Report | None = None  # the snapshot's: values a hook's own rules replace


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


def owned_by(effects, owner: str) -> list:
    """(effect, Settings) of the effects (the registry, effects/__init__.py) with settings on `owner`."""
    return [(effect, effect.settings[owner]) for effect in effects if owner in effect.settings]


def read_frame_values(scene, effects, purpose: str = "RENDER", report: boundary.Report | None = None,
                      view_layer=None) -> FrameValues:
    """The scene's settings for one frame: its own (the World or the ambient, the background) and
    each scene effect's frame values, every value through the boundary. The World is the view layer's
    World Override when it has one; with the layer's Sky off (Filter > Environment) there is none, as
    EEVEE renders it: a black background that lights nothing."""
    report = report or boundary.Report()
    props = boundary.scene_settings(scene, report)
    scene_effects = owned_by(effects, "Scene")
    records = boundary.settings_values(scene.shaderdemo, None, f"scene '{scene.name}'", report, scene_effects)
    units = light_units.scene_light_units(scene, props.light_units)
    notes = ()
    sky = view_layer is None or bool(boundary.check_value(view_layer, "use_sky", None, "view layer", report))
    world = (layer_world(scene, view_layer) if view_layer is not None else scene.world) if sky else None
    source = None
    if units == light_units.BLENDER:  # the World as EEVEE lights and shows it; HDR
        color, note = light_units.world_color(world, lambda w: boundary.world_color(w, report))
        color = boundary.computed_color(color, f"world '{world.name}'" if world is not None else "world",
                                        "Background colour x strength", report)
        source = world_nodes.world_source(world)  # an image or a tree to bake: effects/world draws it
        ambient, saturate, notes = color, False, (note,) if note and source is None else ()
        world_background = (*color, 1.0)
    else:
        ambient, saturate = np.array(props.ambient_color, dtype=np.float64), props.saturate
        world_background = (*boundary.world_color(world, report), 1.0) if world is not None else (
            None if sky else (0.0, 0.0, 0.0, 1.0))
    if props.use_background_override or world_background is None:
        background = tuple(props.background_color)
    else:
        background = world_background
    render = boundary.render_settings(scene, report)
    environment = background
    if render.film_transparent:
        background = (0.0, 0.0, 0.0, 0.0)  # premultiplied, as Blender's Render Result is
    values = {effect.name: effect.frame_values(getattr(records, effect.name)) for effect, _ in scene_effects}
    drawn = source is not None and not props.use_background_override and not render.film_transparent
    return FrameValues(ambient=ambient, saturate=saturate, background=background, target_format=props.target_format,
                         purpose=purpose, effects=boundary.OwnerValues(values), light_units=units, notes=notes,
                       filter_size=float(render.filter_size), environment=tuple(environment), world_source=source,
                       light_threshold=float(boundary.check_value(scene.eevee, "light_threshold", None,
                                                                  f"scene '{scene.name}' EEVEE", report)),
                       world_background=drawn)


def build_snapshot(depsgraph, camera: CameraView, mesh_cache: MeshCache, purpose: str, effects,
                   interactive: bool = False, motion_source: motion.MotionSource | None = None) -> SceneSnapshot:
    """Walk the evaluated depsgraph once: drawable objects (cached meshes), lights, settings; then
    each effect's prepare_objects hook, in registry order, before the snapshot freezes.

    purpose 'RENDER' honours hide_render (F12, render_image); 'VIEWPORT' honours viewport hiding.
    `effects` is the registry: each effect's settings are read (through the boundary) and frozen.
    `motion_source` (a render's frame_set): with the scene's Motion Blur on and more than one sample, the
    scene is walked again at the shutter's times for the transforms (scene/motion.py).
    """
    scene = depsgraph.scene_eval
    report = boundary.Report()  # every value read from Blender goes through the boundary
    object_settings, light_settings = owned_by(effects, "Object"), owned_by(effects, "Light")
    view_layer = depsgraph.view_layer
    world = layer_world(scene, view_layer)
    values = read_frame_values(scene, effects, purpose, report, view_layer)
    request = pass_request(view_layer, world, report)
    if purpose != "RENDER":  # the viewport writes no passes; its inspector may show one (of these groups)
        request = replace(request, formats={}, shadow_factors=False, unsupported=())
    values = replace(values, passes=request,
                     world_light_group=getattr(world, "lightgroup", "") if world is not None else "")
    snapshot = SceneSnapshot(camera=camera, values=values,
                             scene_uid=scene.original.session_uid, seconds=boundary.scene_seconds(scene, report),
                             interactive=interactive, warnings=report.warnings, report=report)
    snapshot.warnings.extend(snapshot.values.notes)
    snapshot.warnings.extend(frame_notes(scene, view_layer, purpose, report))
    needed = [hook for hook in (e.hook("mesh_arrays_needed") for e in effects) if hook is not None]
    mesh_cache.arrays_needed = lambda entry, object_values: any(h(entry, object_values, values) for h in needed)
    override = view_layer.material_override  # View Layer > Material Override: every object drawn with it
    surfaces = bool(boundary.check_value(view_layer, "use_solid", None, f"view layer '{view_layer.name}'", report))
    probes = False
    if camera.report is not None:
        report.extend(camera.report)  # what reading the camera's lens replaced
    shutter = None
    sampling = getattr(values, "sampling", None)
    if motion_source is not None and purpose == "RENDER" and sampling is not None:
        shutter = motion.read_shutter(scene, scene.render, report)
    walk = shutter is not None and sampling.render_samples > 1
    moves = (lambda instance: motion.instance_motion(instance, report)) if walk else (lambda _: None)
    sources = MeshSources(depsgraph)
    layer = LayerVisibility(depsgraph.view_layer)
    shared: dict = {}  # what one mesh's instances share (_add_object)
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
        if ob.type == "MESH" and not instance.is_instance and ob.particle_systems and instance.show_particles:
            snapshot.skipped.extend(hair_notes(ob, view_layer))
        if not instance.show_self:  # Object > Instancing > Show Instancer off: its instances only
            continue
        if ob.type == "LIGHT":
            add_light(snapshot, ob, np.array(instance.matrix_world, dtype=np.float64), depsgraph, light_settings)
        elif ob.type == "VOLUME":
            snapshot.warnings.append(volume_note(ob, original))
        elif ob.type in NOT_DRAWN_TYPES:
            snapshot.skipped.append({"object": original.name, "reason": NOT_DRAWN_TYPES[ob.type]})
        elif ob.type == "LIGHT_PROBE":
            probes = True
        elif not surfaces:
            continue
        elif ob.type == "MESH":
            if instance.is_instance and instance.instance_object.type in CURVE_LIKE_TYPES:
                meshed.add(instance.instance_object.original.name)
            settings = (original if instance.is_instance else ob).shaderdemo
            _add_object(snapshot, ob, original, np.array(instance.matrix_world, dtype=np.float64),
                        mesh_cache, sources.source(ob, original, instance.is_instance), settings, object_settings,
                        layer.camera(original, instance), override=override, motion_of=moves(instance), shared=shared)
        elif ob.type == "POINTCLOUD":
            notes = []
            matrix = np.array(instance.matrix_world, dtype=np.float64)
            eye = None if camera.is_orthographic else camera.position
            arrays = point_cloud_arrays(ob.data, notes, matrix, eye, np.linalg.inv(camera.view))
            entry = CacheEntry(signature=(), arrays=arrays, name=original.name)
            snapshot.skipped.extend({"object": original.name, "reason": note} for note in notes)
            _add_object(snapshot, ob, original, matrix, mesh_cache, sources.source(ob, original),
                        original.shaderdemo, object_settings, layer.camera(original, instance), entry, override,
                        motion_of=moves(instance))
        elif ob.type == "CURVES":
            snapshot.skipped.append({"object": original.name, "reason": HAIR})
        elif ob.type in CURVE_LIKE_TYPES and not instance.is_instance:
            curve_like.append((ob, original, np.array(instance.matrix_world, dtype=np.float64),
                               layer.camera(original, instance), moves(instance)))
    for ob, original, matrix, camera_use, motion_of in curve_like:
        if original.name not in meshed:
            _add_object(snapshot, ob, original, matrix, mesh_cache, sources.source(ob, original), ob.shaderdemo,
                        object_settings, camera_use, override=override, motion_of=motion_of)
    # A Geometry Nodes object whose output is only instances has an empty mesh of its own: not worth a note.
    # Neither has one whose metaball is polygonised with its family's basis (Mball.001 with Mball).
    quiet = instancers | metaball_family_members({o.name for _, o, _, _, _ in curve_like if o.type == "META"})
    snapshot.skipped[:] = [s for s in snapshot.skipped if not (s["object"] in quiet and s["reason"] == NO_GEOMETRY)]
    if probes:
        snapshot.warnings.append(LIGHT_PROBES)
    if shutter is not None and sampling.render_samples <= 1:
        snapshot = replace(snapshot, motion=motion.FrameMotion(shutter))  # (a warning: it needs more samples)
    elif shutter is not None:
        snapshot = replace(snapshot, motion=motion.frame_motion(depsgraph, motion_source, shutter, snapshot.objects,
                                                                report))
        snapshot.objects[:] = [ob if ob.instance not in snapshot.motion.objects else
                               replace(ob, motion=snapshot.motion.objects[ob.instance]) for ob in snapshot.objects]
    frame = ObjectFrame(snapshot.values, snapshot.seconds, interactive, mesh_cache, snapshot.warnings,
                        snapshot.report)
    for effect in effects:
        prepare = effect.hook("prepare_objects")
        if prepare is not None:
            snapshot.objects[:] = prepare(snapshot.objects, frame)
    snapshot.local_lights.sort(key=lambda light: light.kind == "AREA")  # the shaders' area loop follows the others
    snapshot.objects[:] = light_linking.receiver_masks(snapshot.objects, snapshot.suns, snapshot.local_lights)
    snapshot.objects[:] = light_reach.reach_masks(snapshot.objects, snapshot.local_lights,
                                                  snapshot.values.light_threshold)
    _split_by_camera(snapshot)
    return snapshot


def _in_light_units(materials: list[MaterialLook], snapshot) -> list[MaterialLook]:
    """The looks as the scene's light units draw them: Principled in the Blender units; in the Original
    units Lambert (as the demo program), a material whose specular is more than Blender's default named."""
    if snapshot.values.light_units == light_units.BLENDER:
        return materials
    for look in materials:
        if look.bsdf is not None and not look.bsdf.plain and look.name:
            snapshot.warnings.append(original_units_warning(look.name, look.bsdf))
    return [replace(look, bsdf=None) if look.bsdf is not None else look for look in materials]


def _split_by_camera(snapshot: SceneSnapshot) -> None:
    """snapshot.objects: what the camera draws; holdouts and shadow_only beside it (scene/visibility.py),
    each object's index its uniform block's place in the three lists in turn."""
    everything = list(snapshot.objects)
    index = 0
    for kind, target in ((DRAW, snapshot.objects), (HOLDOUT, snapshot.holdouts), (HIDDEN, snapshot.shadow_only)):
        target[:] = []
        for ob in everything:
            if ob.camera == kind:
                target.append(ob if ob.index == index else replace(ob, index=index))
                index += 1


def metaball_family_members(names) -> set[str]:
    """Of these metaball object names, those Blender polygonises with their family's basis ('Mball.001'
    is drawn as part of 'Mball', the name without the number, when that one is here too)."""
    members = set()
    for name in names:
        base, _, number = name.rpartition(".")
        if base and number.isdigit() and base in names:
            members.add(name)
    return members


def all_objects(snapshot: SceneSnapshot) -> list[DrawObject]:
    """Every object with a uniform block, in index order: drawn, holdouts, hidden from the camera."""
    return [*snapshot.objects, *snapshot.holdouts, *snapshot.shadow_only]


def _visible(original, instance, purpose: str, view_layer) -> bool:
    if instance.is_instance:
        return True  # the instancer decides, and it is visible or we would not see its instances
    if purpose == "RENDER":
        return not original.hide_render
    return original.visible_get(view_layer=view_layer)


NO_GEOMETRY = "no faces or edges"
HAIR = "hair curves are not drawn (Shader Demo draws meshes, curves and text as meshes, and point clouds)"


def _add_object(snapshot, ob, original, model: np.ndarray, mesh_cache: MeshCache, source, settings,
                object_settings, camera_use: str = DRAW, entry: CacheEntry | None = None, override=None,
                motion_of: tuple | None = None, shared: dict | None = None) -> None:
    """One drawable object: its cached mesh (or `entry`, made for it this frame: a point cloud's
    shapes), drawn with its materials or the view layer's Material Override (`override`); `motion_of`:
    (instance key, motion blur on, steps) when the frame has motion blur (motion.instance_motion).
    `shared`: the settings, mesh and materials of the objects met so far, by what decides them, so that
    10 000 instances of one mesh read them once (their transforms are their own)."""
    if not np.isfinite(model).all():
        snapshot.skipped.append({"object": original.name, "reason": "transform is not finite"})
        return
    # not the evaluated object's pointer: the depsgraph's instance iterator hands its first instances of
    # one object in copies of their own (measured: 12 instances of one mesh were 3 draws for it)
    key = (original.as_pointer(), source.key, settings.as_pointer(), 0 if override is None else override.as_pointer())
    shared = {} if shared is None else shared
    if key not in shared:
        shared[key] = _object_look(snapshot, ob, original, mesh_cache, source, settings, object_settings, entry,
                                   override)
    if shared[key] is not None:
        _append_object(snapshot, original, source, model, *shared[key], camera_use, motion_of)


def _object_look(snapshot, ob, original, mesh_cache, source, settings, object_settings, entry, override):
    """(values, entry, materials) of a drawable object, None (with the reason) when it draws nothing."""
    values = boundary.object_settings(settings, original.name, snapshot.report, object_settings)
    entry = mesh_cache.arrays_for(source, ob, values) if entry is None else entry
    if entry is None:
        snapshot.skipped.append({"object": original.name, "reason": "no mesh"})
        return
    arrays = entry.arrays
    if arrays.dropped_triangles:
        snapshot.skipped.append({"object": original.name,
                                 "reason": f"{arrays.dropped_triangles} triangles with NaN/Inf coordinates not drawn"})
    if arrays.triangle_count == 0 and arrays.edge_count == 0:
        snapshot.skipped.append({"object": original.name, "reason": NO_GEOMETRY})
        return
    if arrays.triangle_count == 0:
        snapshot.skipped.append({"object": original.name, "reason": "no faces (edges shown in wireframe only)"})
    if override is not None:  # every slot, and an object without slots, as EEVEE draws it
        materials = [material_look(override, snapshot.report)] * max(len(ob.material_slots), 1)
    else:
        materials = [material_look(slot.material, snapshot.report) for slot in ob.material_slots]
    materials = _in_light_units(materials or [DEFAULT_LOOK], snapshot)
    volumes = [look.name for look in materials if not look.drawn]
    for name in dict.fromkeys(volumes):
        snapshot.warnings.append(f"object '{original.name}': material '{name}' has only a Volume output: volumes "
                                 "are not drawn, so nothing of its faces is")
    if materials and len(volumes) == len(materials):
        return
    tangent_maps = {look.tangent_uv_map for look in materials} - {None}
    for uv in read_tangents(entry.arrays, ob, sorted(tangent_maps)) if tangent_maps else ():
        snapshot.warnings.append(f"object '{original.name}': its mesh has no UV map '{uv or '(active render)'}' to "
                                 "give a tangent-space Normal Map tangents: the mesh's normals are drawn")
    return values, entry, materials


def _append_object(snapshot, original, source, model, values, entry, materials, camera_use, motion_of) -> None:
    snapshot.objects.append(DrawObject(
        name=original.name, key=source.key, entry=entry, model=model, normal_matrix=normal_matrix(model),
        materials=materials, shading_model=values.shading_model, values=values, index=len(snapshot.objects),
        camera=camera_use, visible_shadow=casts_shadow(original), pass_index=int(original.pass_index),
        light_group=getattr(original, "lightgroup", ""), uid=original.session_uid,
        **({} if motion_of is None else {"instance": motion_of[0], "motion_blur": motion_of[1]}),
    ))
