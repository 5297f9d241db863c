"""The boundary under fuzzing: hypothesis builds whole random scenes (objects, lights, a camera, scene
settings, with NaN, +-inf, huge, tiny, negative and out-of-range values written through ID properties and
RNA) and each one renders: no exception but a UserError for a camera that cannot make an image, no NaN or
Inf pixel, and every value outside its rule named (owner and property) in the frame's `invalid_values`
and warnings. CI runs 100 scenes (4x the bounded profile of tests/core/test_fuzz.py); `HYPOTHESIS_PROFILE=long` runs 2000.
"""

from __future__ import annotations

import math
import os

import bmesh
import bpy
import numpy as np
from helpers.boundary import breaks_rule, resolve, setting_paths
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st


settings.register_profile("ci", max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

SIZE = 16
HOSTILE = [math.nan, math.inf, -math.inf, 0.0, -0.0, -1.0, 1e-30, 1e30, -1e30, 3.4e38, 0.5, 1.0, 2.0, 64.0, 1e4]
FLOATS = st.one_of(st.sampled_from(HOSTILE), st.floats(-100.0, 100.0))
INTS = st.one_of(st.sampled_from([0, -1, 1, 3, 8, 9, 1000, 2**31 - 1, -(2**31)]), st.integers(-20, 20))
SCENE_FIELDS = setting_paths("Scene")
OBJECT_FIELDS = setting_paths("Object")
LIGHT_SETTING_FIELDS = setting_paths("Light")
LIGHT_VALUES = ["color", "energy", "spot_size", "spot_blend", "shadow_soft_size", "cutoff_distance", "exposure",
                "diffuse_factor", "specular_factor", "angle", "shadow_filter_radius", "size", "size_y",
                "spread"]  # (those this light has)
PRINCIPLED_VALUES = ["Metallic", "Roughness", "IOR", "Specular IOR Level", "Transmission Weight"]
CAMERA_VALUES = ["lens", "sensor_width", "clip_start", "clip_end", "ortho_scale", "shift_x"]
SHAPES = {
    "cube": lambda bm: bmesh.ops.create_cube(bm, size=1.0, calc_uvs=True),
    "sphere": lambda bm: bmesh.ops.create_uvsphere(bm, u_segments=8, v_segments=4, radius=0.7, calc_uvs=True),
    "plane": lambda bm: bmesh.ops.create_grid(bm, x_segments=3, y_segments=3, size=2.0, calc_uvs=True),
}


def draw_value(data, struct, name):
    """A value for struct.name in the type Blender stores for it: floats and ints often hostile, enums
    sometimes an int that is no choice, booleans any int."""
    prop = struct.bl_rna.properties[name]
    length = getattr(prop, "array_length", 0)
    if prop.type == "FLOAT":
        element = FLOATS
    elif prop.type == "INT":
        element = INTS
    elif prop.type == "ENUM":
        items = [i.identifier for i in prop.enum_items]
        return data.draw(st.one_of(st.sampled_from(items), st.sampled_from([-1, 99])), label=name)
    else:
        return data.draw(st.integers(-2, 2), label=name)
    if length:
        return data.draw(st.lists(element, min_size=length, max_size=length), label=name)
    return data.draw(element, label=name)


def write(struct, name, value, id_property: bool) -> None:
    if id_property and isinstance(value, (int, float, list)) and not isinstance(value, bool):
        struct[name] = value
    elif isinstance(value, int) and struct.bl_rna.properties[name].type == "ENUM":
        struct[name] = value  # an int behind an enum: as old files and scripts leave them
    else:
        setattr(struct, name, value)


def fuzz_settings(data, group, fields, kind, owner, checks, id_property=True) -> None:
    """kind: a boundary.RULES table for Blender's own values, or "Scene"/"Object"/"Light" for the
    setting paths of an owner's .shaderdemo (its own fields and each effect's, "blur.sigma")."""
    for path in data.draw(st.lists(st.sampled_from(fields), unique=True, max_size=len(fields)), label=f"{kind} fields"):
        struct, name, rules = resolve(group, kind, path) if kind in ("Scene", "Object", "Light") else (group, path, kind)
        if name not in struct.bl_rna.properties:
            continue
        write(struct, name, draw_value(data, struct, name), id_property)
        checks.append((struct, name, rules, owner, path))


# Whole scenes are cheap here (16 x 16, a few low-poly objects: ~30 ms each): 4x the profile's examples.
EXAMPLES = 4 * settings.default.max_examples


@given(data=st.data())
@settings(max_examples=EXAMPLES, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
def test_random_scenes_render_finite_frames_that_name_every_bad_value(addon, data):
    scene = bpy.data.scenes.new("fuzz")
    made: list = []
    checks: list = []
    not_finite_transforms, materials_of = [], {}
    try:
        scene.render.engine = "SHADERDEMO"
        cam_data = bpy.data.cameras.new("FuzzCamera")
        made.append(cam_data)
        cam_data.type = data.draw(st.sampled_from(["PERSP", "ORTHO"]), label="camera type")
        cam_data.ortho_scale = 8.0
        camera = bpy.data.objects.new("FuzzCamera", cam_data)
        scene.collection.objects.link(camera)
        made.append(camera)
        camera.location, camera.rotation_euler = (0.0, -8.0, 6.0), (math.radians(50), 0.0, 0.0)
        scene.camera = camera
        camera_names = data.draw(st.lists(st.sampled_from(CAMERA_VALUES), unique=True, max_size=2), label="camera")
        for name in camera_names:
            setattr(cam_data, name, data.draw(FLOATS, label=name))
        fuzz_settings(data, scene.shaderdemo, SCENE_FIELDS, "Scene", f"scene '{scene.name}'", checks)

        for index in range(data.draw(st.integers(0, 3), label="objects")):
            mesh = bpy.data.meshes.new(f"FuzzMesh{index}")
            made.append(mesh)
            bm = bmesh.new()
            SHAPES[data.draw(st.sampled_from(sorted(SHAPES)), label="shape")](bm)
            bm.to_mesh(mesh)
            bm.free()
            material = bpy.data.materials.new(f"FuzzMaterial{index}")
            made.append(material)
            mesh.materials.append(material)
            ob = bpy.data.objects.new(f"FuzzObject{index}", mesh)
            scene.collection.objects.link(ob)
            made.append(ob)
            ob.location = data.draw(st.tuples(*[st.floats(-3, 3)] * 3), label="location")
            ob.scale = data.draw(st.sampled_from([(1, 1, 1), (2, 0.5, 1), (1e-30, 1, 1), (1e30, 1, 1),
                                                  (math.nan, 1, 1), (-1, 1, 1)]), label="scale")
            if not all(map(math.isfinite, ob.scale)):
                not_finite_transforms.append(ob.name)
            materials_of[f"material '{material.name}'"] = ob.name
            if data.draw(st.booleans(), label="bad colour"):
                material.diffuse_color = data.draw(st.lists(FLOATS, min_size=4, max_size=4), label="diffuse")
                checks.append((material, "diffuse_color", "material", f"material '{material.name}'", "diffuse_color"))
            principled = next((n for n in material.node_tree.nodes if n.type == "BSDF_PRINCIPLED"), None) \
                if material.node_tree is not None else None
            for name in PRINCIPLED_VALUES if principled is not None else ():  # GGX inputs: the pixels stay finite
                if data.draw(st.booleans(), label=f"principled {name}"):
                    principled.inputs[name].default_value = data.draw(FLOATS, label=name)
            fuzz_settings(data, ob.shaderdemo, OBJECT_FIELDS, "Object", f"object '{ob.name}'", checks)

        lights = []
        for index in range(data.draw(st.integers(0, 3), label="lights")):
            kind = data.draw(st.sampled_from(["SUN", "SPOT", "POINT", "AREA"]), label="light type")
            light = bpy.data.lights.new(f"FuzzLight{index}", kind)
            made.append(light)
            ob = bpy.data.objects.new(f"FuzzLight{index}", light)
            scene.collection.objects.link(ob)
            made.append(ob)
            ob.location, ob.rotation_euler = (index - 1.0, -2.0, 4.0), (0.4, 0.2 * index, 0.0)
            light.use_shadow = data.draw(st.booleans(), label="shadow")
            if kind == "AREA":
                light.shape = data.draw(st.sampled_from(["SQUARE", "RECTANGLE", "DISK", "ELLIPSE"]), label="shape")
            owner = f"light '{ob.name}'"
            fuzz_settings(data, light, LIGHT_VALUES, "light", owner, checks, id_property=False)
            fuzz_settings(data, light.shaderdemo, LIGHT_SETTING_FIELDS, "Light", owner, checks)
            lights.append(owner)

        expected = [(owner, path) for struct, name, kind, owner, path in checks if breaks_rule(struct, name, kind)]
        try:
            image = addon.render_image(scene, SIZE, SIZE)
        except addon.UserError as error:  # only a camera that cannot make an image may stop the frame
            assert f"camera '{camera.name}'" in str(error) and "cannot make an image" in str(error), str(error)
            assert camera_names, str(error)
            return
        stats = addon.last_frame_stats()
        assert np.isfinite(image).all()
        # a screen-space outline's width is checked again in pixels ("outline.width (pixels)"): the same field
        flagged = {(i["owner"], i["property"].removesuffix(" (pixels)")) for i in stats["invalid_values"]}
        warnings = "\n".join(stats["warnings"])
        skipped_lights = {i["owner"] for i in stats["invalid_values"] if i["outcome"].endswith("not used")}
        skipped = {note["object"]: note["reason"] for note in stats["skipped"]}
        for name in not_finite_transforms:  # named as a skipped object, its settings and materials not read
            assert skipped.get(name) == "transform is not finite", stats["skipped"]
        skipped_objects = {f"object '{name}'" for name in not_finite_transforms}
        for owner, name in expected:
            if owner in skipped_lights:  # a light whose value skips it is checked no further
                continue
            if materials_of.get(owner) in not_finite_transforms or owner in skipped_objects:
                continue  # a skipped object's settings and materials are not read
            assert (owner, name) in flagged, (owner, name, stats["warnings"])
            assert f"{owner}: {name} = " in warnings
        for owner in skipped_lights:
            assert owner in lights
        # nothing is flagged that was not set wrong (every flag names a value this example wrote)
        assert flagged <= set(expected) | {(o, p) for _s, _n, _k, o, p in checks}, (flagged, expected)
    finally:
        objects = [d for d in made if isinstance(d, bpy.types.Object)]
        bpy.data.batch_remove(objects)
        bpy.data.batch_remove([d for d in made if not isinstance(d, bpy.types.Object)])
        bpy.data.scenes.remove(scene)
