"""Nothing a scene holds can break a frame: every setting the snapshot reads, set through ID properties
(as scripts, drivers, old files and other add-ons do, skipping Blender's clamping) or through RNA (which
lets NaN in) to NaN, +-inf, 0, negative and 1e30, still renders a finite frame, and every value outside
its rule is named (owner, property, value) in the frame's warnings and `invalid_values`."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers import normal_map_cases
from helpers.boundary import breaks_rule, resolve, setting_paths
from helpers.scenes import cube, link, ortho_camera, sphere, sun

from shaderdemo_addon.scene import boundary, render_passes
from shaderdemo_addon.blender.demos import add_spot
from shaderdemo_addon.effects import EFFECTS

SIZE = 20
FLOATS = (math.nan, math.inf, -math.inf, 0.0, -1.0, 1e30)
INTS = (0, -1, 2**31 - 1, -(2**31))
BAD_ENUMS = (99, -1)  # stored as ints behind an enum: Blender reads them as no choice ("")


@pytest.fixture(scope="module")
def everything(addon):
    """One scene that reads every setting: blur, wireframe, widgets, a waving, tessellated, hull-outlined
    sphere, a cel cube with a screen outline and soft edges, a floor, a holdout, a Blended glass cube,
    shadowed sun and spot, a point light with a highlight."""
    scene = bpy.data.scenes.new("boundary")
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    props = scene.shaderdemo
    props.use_background_override = props.widgets.in_render = True
    for effect in EFFECTS:  # every scene effect with a toggle on (blur, wireframe, ...: from the registry)
        settings = effect.settings.get("Scene")
        if settings is not None and settings.toggle is not None:
            setattr(getattr(props, effect.name), settings.toggle, True)
    ortho_camera(scene, 4.0, location=(0.0, -6.0, 6.0), rotation=(math.radians(45), 0.0, 0.0))
    floor = cube(scene, "Floor", size=1.0)
    floor.scale = (4.0, 4.0, 0.05)
    floor.data.uv_layers.new(name="UVMap")  # a unit square on each face
    floor.data.materials[0] = normal_map_cases.normal_material({})  # a tangent-space Normal Map: the normal slot
    tree = floor.data.materials[0].node_tree  # its image's Alpha into Roughness: the Principled maps
    tree.links.new(next(n for n in tree.nodes if n.type == "TEX_IMAGE").outputs["Alpha"],
                   tree.nodes["Principled BSDF"].inputs["Roughness"])
    ball = sphere(scene, "Ball", segments=12, rings=6)
    ball.location.z = 1.0
    s = ball.shaderdemo
    for effect in EFFECTS:  # every object effect with a toggle on (wave, tessellation, outline, ...: the registry's)
        settings = effect.settings.get("Object")
        if settings is not None and settings.toggle is not None:
            setattr(getattr(s, effect.name), settings.toggle, True)
    s.tessellation.edge_factor = s.tessellation.inside_factor = 2.0
    box = cube(scene, "Box", size=0.8)
    box.location = (1.4, 0.0, 0.6)
    b = box.shaderdemo
    b.shading_model, b.outline.enabled, b.outline.mode, b.cel.soft_edges = "CEL", True, "SCREEN", True
    hole = cube(scene, "Hole", size=0.5)
    hole.location, hole.is_holdout = (-1.4, 0.0, 0.4), True
    glass = cube(scene, "Glass", size=0.5)  # a Blended material: the blended pass
    glass.location = (-1.4, 1.2, 0.5)
    material = glass.active_material
    if material.node_tree is None:  # 4.x: a new material has no nodes until asked
        material.use_nodes = True
    material.node_tree.nodes["Principled BSDF"].inputs["Alpha"].default_value = 0.5
    material.surface_render_method = "BLENDED"
    material.use_transparent_shadow = False  # an opaque shadow, as ours (else named in the warnings)
    sun(scene, "Sun", (1.0, 0.9, 0.8), (0.3, -0.4, 1.0), 1.0, shadow=True)
    spot = add_spot(scene, "Spot", (-2.0, -2.0, 4.0), (0.0, 0.0, 0.0), power=400.0, distance=12.0, shadow=True)
    spot.data.shaderdemo.local_lights.use_specular = True
    point = link(scene, "Point", bpy.data.lights.new("Point", "POINT"))
    point.location = (1.0, -2.0, 2.0)
    point.data.energy = 200.0
    point.data.shaderdemo.local_lights.use_specular = True
    point.data.shaderdemo.local_lights.falloff = "INVERSE_SQUARE"
    view_layer = scene.view_layers[0]  # every render pass we make (scene/render_passes.py), a light group
    for flag in (*render_passes.MADE, *render_passes.OURS):
        setattr(view_layer.shaderdemo if flag in render_passes.OURS else view_layer, flag, True)
    view_layer.shaderdemo.use_pass_shadow_factors = True
    view_layer.lightgroups.add(name="key")
    scene.objects["Sun"].lightgroup = "key"
    yield scene
    objects = list(scene.objects)
    data = [ob.data for ob in objects if ob.data is not None]
    bpy.data.batch_remove(objects)
    bpy.data.batch_remove([d for d in data if d.users == 0])
    bpy.data.scenes.remove(scene)


def sweep_values(struct, name) -> tuple:
    prop = struct.bl_rna.properties[name]
    if prop.type == "FLOAT":
        return FLOATS
    if prop.type == "INT":
        return INTS
    if prop.type == "ENUM":
        return BAD_ENUMS
    return (2, -1, 0)  # booleans: any int is a valid truth value


def set_value(struct, name, value, through_id_property: bool) -> None:
    prop = struct.bl_rna.properties[name]
    length = getattr(prop, "array_length", 0)
    stored = [value] * length if length else value
    if through_id_property:
        struct[name] = stored
    else:
        setattr(struct, name, stored)


def render_and_check(addon, scene, struct, name, kind, owner, path=None):
    path = path or name  # the name the boundary reports: an effect's field with its group
    expect_warning = breaks_rule(struct, name, kind)
    shown = boundary._format(tuple(getattr(struct, name)) if boundary._field(struct, name).length
                             else getattr(struct, name))
    image = addon.render_image(scene, SIZE, SIZE)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all(), (owner, name, shown)
    flagged = [i for i in stats["invalid_values"] if i["property"] == path and i["owner"] == owner]
    if expect_warning:
        assert flagged, (owner, name, shown, stats["warnings"])
        line = next(w for w in stats["warnings"] if w.startswith(f"{owner}: {path} = "))
        if boundary._field(struct, name).kind != "ENUM":
            assert shown in line, (line, shown)
    else:
        assert not flagged, (owner, name, shown, flagged)
    return image


def restore(struct, name, value) -> None:
    if name in struct.keys():
        del struct[name]
    setattr(struct, name, value)


def sweep(addon, scene, group, path, owner_type, owner) -> None:
    """Every hostile value of the setting `path` of `group` (an owner's .shaderdemo), set through its ID
    property, one frame each; then put back."""
    struct, name, kind = resolve(group, owner_type, path)
    saved = getattr(struct, name)
    saved = tuple(saved) if boundary._field(struct, name).length else saved
    try:
        for value in sweep_values(struct, name):
            set_value(struct, name, value, through_id_property=True)
            render_and_check(addon, scene, struct, name, kind, owner, path)
    finally:
        restore(struct, name, saved)


@pytest.mark.parametrize("name", setting_paths("Scene"))
def test_every_scene_setting(addon, everything, name):
    sweep(addon, everything, everything.shaderdemo, name, "Scene", f"scene '{everything.name}'")


@pytest.mark.parametrize("name", setting_paths("Object"))
@pytest.mark.parametrize("object_name", ["Ball", "Box"])
def test_every_object_setting(addon, everything, name, object_name):
    sweep(addon, everything, everything.objects[object_name].shaderdemo, name, "Object", f"object '{object_name}'")


@pytest.mark.parametrize("name", setting_paths("Light"))
@pytest.mark.parametrize("light_name", ["Spot", "Point"])
def test_every_light_setting(addon, everything, name, light_name):
    sweep(addon, everything, everything.objects[light_name].data.shaderdemo, name, "Light", f"light '{light_name}'")


BLENDER_LIGHT_VALUES = ["color", "energy", "spot_size", "spot_blend", "shadow_soft_size", "cutoff_distance",
                        "diffuse_factor", "specular_factor", "angle"]
BLENDER_LIGHT_VALUES += ["exposure"] if "exposure" in bpy.types.Light.bl_rna.properties else []  # 4.5+
ONLY = {"spot_size": "Spot", "spot_blend": "Spot", "angle": "Sun"}


@pytest.mark.parametrize("light_name,name", [(light, name) for light in ("Sun", "Spot", "Point")
                                             for name in BLENDER_LIGHT_VALUES if ONLY.get(name, light) == light])
def test_every_blender_light_value(addon, everything, name, light_name):
    """Blender's own light properties take no ID properties, but RNA lets NaN through their setters."""
    light = everything.objects[light_name].data
    saved = getattr(light, name)
    saved = tuple(saved) if boundary._field(light, name).length else saved
    try:
        for value in FLOATS:
            set_value(light, name, value, through_id_property=False)
            skipped = boundary.RULES["light"][name].not_finite == boundary.SKIP and not all(
                map(math.isfinite, np.atleast_1d(getattr(light, name))))
            render_and_check(addon, everything, light, name, "light", f"light '{light_name}'")
            stats = addon.last_frame_stats()
            used = stats["suns"] + stats["local_lights"]
            assert used == (2 if skipped else 3), (name, value, stats["warnings"])
            if skipped:
                assert any(w.startswith(f"light '{light_name}': {name} = ") and w.endswith("the light is not used")
                           for w in stats["warnings"])
    finally:
        setattr(light, name, saved)


def test_material_and_world_colours(addon, everything):
    material = everything.objects["Ball"].active_material
    saved = tuple(material.diffuse_color)
    world = bpy.data.worlds.new("Boundary World")
    everything.world, everything.shaderdemo.use_background_override = world, False
    units = everything.shaderdemo.light_units
    everything.shaderdemo.light_units = "ORIGINAL"  # the World's colour is the background (Blender units read its nodes)
    try:
        for value in FLOATS:
            material.diffuse_color = (value,) * 4
            world.color = (value,) * 3
            render_and_check(addon, everything, material, "diffuse_color", "material", f"material '{material.name}'")
            render_and_check(addon, everything, world, "color", "world", f"world '{world.name}'")
    finally:
        material.diffuse_color = saved
        everything.shaderdemo.light_units = units
        everything.world, everything.shaderdemo.use_background_override = None, True
        bpy.data.worlds.remove(world)


def test_the_issue_cases(addon, everything):
    """The reports: an infinite wave speed stopped the frame with `math domain error`, a negative
    wavelength became 1e-6 (noise), NaN colours made NaN pixels."""
    ball = everything.objects["Ball"].shaderdemo
    good = addon.render_image(everything, SIZE, SIZE)
    try:
        ball.wave["speed"] = math.inf
        ball.wave["length"] = -2.0
        ball.outline["color"] = [math.nan] * 3
        everything.objects["Box"].shaderdemo.cel["factors"] = [math.nan] * 8
        everything.shaderdemo["background_color"] = [math.nan] * 4
        image = addon.render_image(everything, SIZE, SIZE)
        stats = addon.last_frame_stats()
    finally:
        for group, key in ((ball.wave, "speed"), (ball.wave, "length"), (ball.outline, "color")):
            del group[key]
        del everything.objects["Box"].shaderdemo.cel["factors"]
        del everything.shaderdemo["background_color"]
    assert np.isfinite(image).all()
    warnings = "\n".join(stats["warnings"])
    for expected in ("object 'Ball': wave.speed = inf is not a finite number: 0.5 (the default) used",
                     "object 'Ball': wave.length = -2 is outside [0.01, 1e+06]: 2 (the default) used",
                     "object 'Ball': outline.color = (nan, nan, nan)", "object 'Box': cel.factors = (nan,",
                     f"scene '{everything.name}': background_color = (nan, nan, nan, nan)"):
        assert expected in warnings
    # every bad value fell back to its default, and the defaults are what the scene had: the same frame
    assert np.array_equal(image, good)
    # and the Last Frame panel lists them (drawn headless, as in test_shader_reload)
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    shown = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats)
    assert "object 'Ball': wave.speed = inf is not a finite number: 0.5 (the default) used" in shown


CAMERA_VALUES = {"PERSP": ["lens", "sensor_width", "sensor_height", "clip_start", "clip_end", "shift_x", "shift_y"],
                 "ORTHO": ["ortho_scale", "clip_start", "clip_end", "shift_x", "shift_y"]}


@pytest.mark.parametrize("kind,name", [(k, n) for k, values in CAMERA_VALUES.items() for n in values])
def test_a_camera_that_cannot_make_an_image_is_a_user_error(addon, everything, kind, name):
    camera = everything.camera.data
    saved_type, saved = camera.type, getattr(camera, name)
    camera.type = kind
    try:
        for value in FLOATS:
            setattr(camera, name, value)
            read = getattr(camera, name)
            rule = boundary.RULES["camera"][name]
            low, high = (float(np.float32(v)) for v in (rule.low, rule.high))  # a float32 property's bounds
            bad = not math.isfinite(read) or not low <= read <= high
            if name == "clip_end":
                bad = bad or read <= camera.clip_start
            if name == "clip_start":
                bad = bad or read >= camera.clip_end
            if bad:
                with pytest.raises(addon.UserError, match=rf"camera '{everything.camera.name}'.*cannot make an image"):
                    addon.render_image(everything, SIZE, SIZE)
            else:
                assert np.isfinite(addon.render_image(everything, SIZE, SIZE)).all()
    finally:
        setattr(camera, name, saved)
        camera.type = saved_type


def test_nan_lens_in_the_viewport_is_reported_not_raised(addon, everything):
    from helpers.viewport import Viewport

    camera = everything.camera.data
    camera.type, camera.lens = "PERSP", math.nan
    viewport = Viewport(everything, SIZE, SIZE)
    try:
        viewport.draw()
    finally:
        viewport.free()
        camera.type, camera.lens = "ORTHO", 50.0
    assert any("cannot make an image" in message for _kind, message in viewport.engine.reports), \
        viewport.engine.reports


def test_an_unlisted_field_is_checked_by_blenders_own_limits(addon, everything):
    """A field read that the rule table does not list still passes through the boundary."""
    report = boundary.Report()
    settings = everything.objects["Ball"].shaderdemo.tessellation
    settings["edge_factor"] = 1e9
    try:
        checked = boundary.Checked(settings, {}, "object 'Ball'", report, fields=())
        assert checked.edge_factor == 64.0  # Blender's hard maximum
    finally:
        del settings["edge_factor"]
    assert report.issues[0]["property"] == "edge_factor" and report.issues[0]["value"] == "1e+09"


# Effects the sweep scene turns on that add no pass of their own in it and fill no slot, and what shows
# they ran (a slot filler shows in the stats' `slot_fillers`: it is drawn inside others' passes).
SEEN_IN_STATS = {
    "tessellation": lambda stats: stats["tessellated"] == ["Ball"],  # on the CPU, before the draws
    "local_lights": lambda stats: stats["local_lights"] == 2,  # in the surface passes
    "sampling": lambda stats: stats["samples"] == stats["samples_target"] >= 1,  # runs the others' passes per sample
    # it lists the stages this frame produced; it shows the final image (a stage would replace the frame
    # the sweep checks), so it adds no pass
    "inspector": lambda stats: stats["stages"][0] == "FINAL" and len(stats["stages"]) > 1,
    # it has no settings; the sweep's World is one colour, so it makes no maps and no pass (its own
    # tests, tests/effects/test_world_light.py, draw Worlds that are not)
    "world": lambda stats: stats["world_light"] is None,
}


def test_the_sweep_scene_runs_every_pass(addon, everything, monkeypatch):
    """The sweep means something only if every effect reads its settings in that scene: every effect of
    the registry adds its passes to that frame (the passes it returned, recorded as it returns them), or
    shows in the frame's stats that it ran."""
    from shaderdemo_addon.render.renderer import get_renderer

    added = {}
    for effect in EFFECTS:
        if hasattr(effect.module, "passes"):
            def recorded(snapshot, plan, graph, passes=effect.module.passes, name=effect.name):
                result = passes(snapshot, plan, graph)
                added[name] = [render_pass.name for render_pass in result]
                return result
            monkeypatch.setattr(effect.module, "passes", recorded)
    get_renderer().forget_scene_data()  # meshes tessellated and shadow maps rendered in this frame
    addon.render_image(everything, SIZE, SIZE)
    stats = addon.last_frame_stats()
    drawing = {name for name, names in added.items() if names}
    filling = {name for names in stats["slot_fillers"].values() for name in names}
    assert drawing | filling | set(SEEN_IN_STATS) == {e.name for e in EFFECTS}, (added, stats["slot_fillers"])
    assert not (drawing | filling) & set(SEEN_IN_STATS), added
    assert all(check(stats) for check in SEEN_IN_STATS.values()), stats
    assert [n for names in added.values() for n in names] == stats["passes"]  # each ran, in the order added
    assert {m["light"] for m in stats["shadow_maps"] if m["rendered"]} == {"Sun", "Spot", "Point"}
    assert stats["warnings"] == [] and stats["invalid_values"] == []


def test_a_non_finite_world_background_node_in_blender_units(addon, everything):
    """Blender units take the ambient from the World's Background node (colour x strength): a value
    made from Blender's numbers, checked like one read."""
    world = bpy.data.worlds.new("Node World")
    if world.node_tree is None or not world.node_tree.nodes:
        world.use_nodes = True  # 4.x: a new World has no nodes until asked (5.0 always has them)
    background = next(n for n in world.node_tree.nodes if n.type == "BACKGROUND")
    everything.world, everything.shaderdemo.use_background_override = world, False
    units = everything.shaderdemo.light_units
    everything.shaderdemo.light_units = "BLENDER"
    try:
        background.inputs["Strength"].default_value = 1e30
        image = addon.render_image(everything, SIZE, SIZE)
        issues = [i for i in addon.last_frame_stats()["invalid_values"] if i["owner"] == "world 'Node World'"]
        assert np.isfinite(image).all() and issues and issues[0]["property"] == "Background colour x strength"
    finally:
        everything.shaderdemo.light_units = units
        everything.world, everything.shaderdemo.use_background_override = None, True
        bpy.data.worlds.remove(world)


def test_a_float_propertys_own_minimum_passes_its_rule(addon, scene):
    """Finding 10: the Wavelength at its own UI minimum (0.01, which Blender keeps as the float32
    0.0099999998) was rejected as out of range by the rule's float64 0.01 and replaced by the default 2:
    the wave drawn was another. A rule's bounds are compared in the property's float32; a shorter
    wavelength set through the ID property is still replaced, with a warning."""
    plane = link(scene, "Water", bpy.data.meshes.new("Water"))
    plane.data.from_pydata([(x, y, 0.0) for y in np.linspace(-1, 1, 41) for x in np.linspace(-1, 1, 41)], [],
                           [(j * 41 + i, j * 41 + i + 1, (j + 1) * 41 + i + 1, (j + 1) * 41 + i)
                            for j in range(40) for i in range(40)])
    ortho_camera(scene, 3.0, (0.0, -4.0, 4.0), (math.radians(45), 0.0, 0.0))  # from above at 45 degrees
    sun(scene, "Sun", (1.0, 1.0, 1.0), (1.0, -0.5, 1.0))
    wave = plane.shaderdemo.wave
    wave.enabled, wave.height = True, 0.3
    wave.length = boundary.MIN_WAVELENGTH  # through RNA, as the UI's minimum
    assert wave.length != boundary.MIN_WAVELENGTH  # float32 0.0099999998
    shortest = addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert stats["invalid_values"] == [] and not any("length" in w for w in stats["warnings"])
    wave.length = 2.0
    assert not np.allclose(addon.render_image(scene, 32, 32), shortest)  # not the default's wave
    wave["length"] = 0.001  # an ID property below the rule: replaced by the default, named
    assert np.allclose(addon.render_image(scene, 32, 32), addon.render_image(scene, 32, 32))
    assert [v["property"] for v in addon.last_frame_stats()["invalid_values"]] == ["wave.length"]
