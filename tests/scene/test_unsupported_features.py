"""No silently wrong image: one scene holding every scene feature Shader Demo does not draw (the
"warned" rows of docs/manual.md's table "Every scene feature"), rendered once through F12, names each
in its warnings or its skipped list; each feature alone on a plain scene is named too, and the plain
scene names nothing."""

from __future__ import annotations

import math

import bpy
import pytest

from helpers import material_cases, scene_feature_cases as cases
from helpers.renders import render_to_exr
from helpers.scenes import link


def _principled(scene, name: str, x: float, **inputs):
    """A small plane at x with a Principled material whose inputs are set (`Noise_Bump`: a Bump of a
    Noise Texture into its Normal)."""
    material, nodes, links, principled, _ = material_cases.node_material(name)
    for key, value in inputs.items():
        if key == "Noise_Bump":
            bump = nodes.new("ShaderNodeBump")
            links.new(nodes.new("ShaderNodeTexNoise").outputs[0], bump.inputs["Height"])
            links.new(bump.outputs[0], principled.inputs["Normal"])
        else:
            principled.inputs[key.replace("_", " ")].default_value = value
    return _plane(scene, name, x, material)


def _textured_roughness(scene, name: str, x: float):
    """A Principled whose Roughness comes from a Noise Texture (drawn with the socket's own value)."""
    material, nodes, links, principled, _ = material_cases.node_material(name)
    links.new(nodes.new("ShaderNodeTexNoise").outputs["Fac"], principled.inputs["Roughness"])
    return _plane(scene, name, x, material)


def _plane(scene, name: str, x: float, material):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x - 0.05, -0.05, 0), (x + 0.05, -0.05, 0), (x + 0.05, 0.05, 0), (x - 0.05, 0.05, 0)], [],
                     [(0, 1, 2, 3)])
    mesh.materials.append(material)
    return link(scene, name, mesh)


def _surface_and(output_input: str, name: str):
    material, nodes, links, _, output = material_cases.node_material(name)
    node = nodes.new("ShaderNodeVolumePrincipled" if output_input == "Volume" else "ShaderNodeDisplacement")
    links.new(node.outputs[0], output.inputs[output_input])
    return material


def _fallback(node_kind: str, name: str):
    material, nodes, links, _, output = material_cases.node_material(name)
    links.new(nodes.new(node_kind).outputs[0], output.inputs["Surface"])
    return material


def _light(scene, name: str, kind: str, **values):
    light = bpy.data.lights.new(name, kind)
    for key, value in values.items():
        setattr(light, key, value)
    ob = link(scene, name, light)
    ob.location = (0.0, 0.0, 2.0)
    return ob


def _world_volume(scene):
    world = scene.world
    tree = world.node_tree
    output = next(n for n in tree.nodes if n.type == "OUTPUT_WORLD")
    tree.links.new(tree.nodes.new("ShaderNodeVolumePrincipled").outputs[0], output.inputs["Volume"])


def _grease_pencil(scene):
    data = bpy.data.grease_pencils_v3.new("Sketch") if hasattr(bpy.data, "grease_pencils_v3") else \
        bpy.data.grease_pencils.new("Sketch")
    link(scene, "Sketch", data)


# feature -> (what builds it in the plain scene, a text its warning or skipped note holds); each note names
# the owner (object, material, light, camera, world, scene or view layer) and the feature
FEATURES = {
    "Principled roughness from a texture": (lambda s: _textured_roughness(s, "Brushed", -0.9),
                                            "material 'Brushed': its Principled 'Roughness' comes from node"),
    "Principled transmission (glass)": (lambda s: _principled(s, "Glassy", -0.75, Transmission_Weight=1.0),
                                        "material 'Glassy': its Principled transmission ('Transmission Weight' 1) "
                                        "shows the World through it, not the objects behind"),
    "Principled coat": (lambda s: _principled(s, "Lacquer", -0.6, Coat_Weight=1.0), "material 'Lacquer': its Principled coat"),
    "Principled sheen": (lambda s: _principled(s, "Velvet", -0.45, Sheen_Weight=1.0), "material 'Velvet': its Principled sheen"),
    "Principled subsurface": (lambda s: _principled(s, "Skin", -0.3, Subsurface_Weight=1.0),
                              "material 'Skin': its Principled subsurface scattering"),
    "Bump of a procedural texture": (lambda s: _principled(s, "Bumpy", 0.0, Noise_Bump=True),
                                     "material 'Bumpy': its 'Normal' input (node 'Noise Texture'"),
    "Volume beside a surface": (lambda s: _plane(s, "Smoky", 0.15, _surface_and("Volume", "Smoky")),
                                "material 'Smoky': its Volume output is not drawn"),
    "Displacement": (lambda s: _plane(s, "Rough", 0.3, _surface_and("Displacement", "Rough")),
                     "material 'Rough': its Displacement output is not drawn"),
    "volume-only material": (lambda s: _plane(s, "Mist", 0.45, cases.volume_material("Mist fog")),
                             "object 'Mist': material 'Mist fog' has only a Volume output"),
    "a node not read (Glass BSDF)": (lambda s: _plane(s, "Bottle", 0.6, _fallback("ShaderNodeBsdfGlass", "Bottle")),
                                     "material 'Bottle': node 'Glass BSDF'"),
    "Mesh to Volume": (cases.mesh_to_volume, "object 'Cloud': its volume (material 'Cloud fog') is not drawn"),
    "particle hair": (cases.particle_hair, "Furry: particle system 'Fur' (hair, 300 strands) is not drawn"),
    "Grease Pencil": (_grease_pencil, "Sketch: Grease Pencil objects are not drawn"),
    "light probe": (lambda s: link(s, "Probe", bpy.data.lightprobes.new("Probe", "SPHERE")), "light probes are not used"),
    "Freestyle": (lambda s: setattr(s.render, "use_freestyle", True), "Freestyle lines are not drawn"),
    "view layer samples": (lambda s: setattr(s.view_layers[0], "samples", 4), "its Samples override (4) is not read"),
    "world volume": (_world_volume, "its Volume (world fog) is not drawn"),
    "an area light's spread": (lambda s: _light(s, "Panel", "AREA", spread=math.radians(30.0)),
                               "light 'Panel': spread = 30 deg (Cycles' emission cone) is not drawn"),
    # a light's temperature, exposure, factors and linking are drawn (tests/scene/test_light_properties.py,
    # tests/effects/test_light_linking.py); what of a light is not drawn is named by scene/lights.py
    "a square spot": (lambda s: _light(s, "Square", "SPOT", use_square=True),
                      "light 'Square': use_square = True (a square cone) is not drawn"),
}


def plain_scene(scene):
    """The lit plane of the material cases (Blender units, a sun, a black World), no shadows."""
    plane = material_cases.base_scene(scene)
    material, _, _, principled, _ = material_cases.node_material("Plain")
    plane.data.materials.append(material)
    plane.scale = (0.3, 0.3, 1.0)
    scene.render.resolution_x = scene.render.resolution_y = 32
    scene.camera.data.type, scene.camera.data.lens = "PERSP", 35.0
    scene.camera.rotation_euler = (math.radians(10.0), 0.0, 0.0)


def notes(addon) -> str:
    stats = addon.last_frame_stats()
    return "\n".join([*stats["warnings"], *(f"{s['object']}: {s['reason']}" for s in stats["skipped"])])


@pytest.fixture
def plain(scene):
    before = {kind: set(getattr(bpy.data, kind)) for kind in
              ("materials", "worlds", "node_groups", "lights", "collections", "lightprobes")}
    plain_scene(scene)
    yield scene
    for ob in list(scene.objects):
        bpy.data.objects.remove(ob)
    for kind, old in before.items():
        bpy.data.batch_remove([d for d in getattr(bpy.data, kind) if d not in old])


def test_the_plain_scene_names_nothing(addon, plain, tmp_path):
    render_to_exr(plain, tmp_path / "plain.exr", as_active=True)
    assert notes(addon) == ""


def test_one_scene_with_every_unsupported_feature_names_each(addon, plain, tmp_path):
    for build, _ in FEATURES.values():
        build(plain)
    render_to_exr(plain, tmp_path / "everything.exr", as_active=True)
    said = notes(addon)
    missing = [feature for feature, (_, text) in FEATURES.items() if text not in said]
    assert not missing, said


@pytest.mark.parametrize("feature", list(FEATURES))
def test_each_feature_alone_is_named(addon, plain, tmp_path, feature):
    build, text = FEATURES[feature]
    build(plain)
    render_to_exr(plain, tmp_path / "one.exr", as_active=True)
    assert text in notes(addon)
