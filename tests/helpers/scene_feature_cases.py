"""Scenes a user builds to see what a render engine does with a scene feature: point clouds of small
and varying radii, Backface Culling (camera and shadow) and Show Backface, the view layer's Material
Override, volume-only materials and a fog box, particle hair, a missing image. Shared by
benchmarks/eevee_scene_features.py (which renders them with EEVEE and Workbench and prints the
numbers) and tests/scene/test_scene_features.py (which holds them and renders with ours).

Each builder fills a new, empty scene and returns what the measurement reads (`measure(image)`).
Lit cases use material_cases.base_scene: a white sun of strength pi straight above in Blender's
light units (a diffuse albedo renders as itself), a black World, the Standard view transform.
"""

from __future__ import annotations

import base64
import math

import bpy
import numpy as np

from . import material_cases
from .scenes import geometry_nodes_tree, link, ortho_camera

POINTS_SIZE = 128  # pixels a side of the point-cloud cases
POINTS_SCALE = 2.2  # their orthographic scale


def coverage(image: np.ndarray) -> np.ndarray:
    """Where an image over a transparent film is covered (alpha above 0.5)."""
    return image[..., 3] > 0.5


def iou(a: np.ndarray, b: np.ndarray) -> float:
    union = np.logical_or(a, b).sum()
    return float(np.logical_and(a, b).sum() / union) if union else 1.0


def pack_mask(mask: np.ndarray) -> str:
    """A boolean image as text (its bits, base64): how tests/data/scene_features.json keeps Workbench's."""
    return base64.b64encode(np.packbits(mask.astype(bool).ravel()).tobytes()).decode()


def unpack_mask(text: str, shape) -> np.ndarray:
    bits = np.unpackbits(np.frombuffer(base64.b64decode(text), np.uint8))
    return bits[: shape[0] * shape[1]].reshape(tuple(shape)).astype(bool)


def one_sample(scene, size: int) -> None:
    """`size` x `size`, one unjittered sample in every engine (ours, Workbench's Render AA off, EEVEE's
    1 sample), filter 0, a transparent film: pixel centres decide coverage, as a rasteriser's do."""
    render = scene.render
    render.resolution_x = render.resolution_y = size
    render.resolution_percentage = 100
    render.filter_size = 0.0
    render.film_transparent = True
    scene.display.render_aa = "OFF"
    scene.eevee.taa_render_samples = 1
    if hasattr(scene, "shaderdemo"):
        scene.shaderdemo.sampling.render_samples = 1


# --- point clouds -------------------------------------------------------------------------------

def _points_tree(name: str, radius_attribute: bool):
    """Geometry Nodes: the mesh's vertices as points (Mesh to Points), the radius from the mesh's
    `radius` point attribute (Named Attribute), or no radius attribute at all (removed)."""
    tree, group_in, group_out = geometry_nodes_tree(name)
    to_points = tree.nodes.new("GeometryNodeMeshToPoints")
    tree.links.new(group_in.outputs[0], to_points.inputs["Mesh"])
    last = to_points.outputs["Points"]
    if radius_attribute:
        named = tree.nodes.new("GeometryNodeInputNamedAttribute")
        named.data_type = "FLOAT"
        named.inputs["Name"].default_value = "radius"
        tree.links.new(named.outputs["Attribute"], to_points.inputs["Radius"])
    else:
        remove = tree.nodes.new("GeometryNodeRemoveAttribute")
        remove.inputs["Name"].default_value = "radius"
        tree.links.new(last, remove.inputs["Geometry"])
        last = remove.outputs["Geometry"]
    tree.links.new(last, group_out.inputs[0])
    return tree


def points_object(scene, name: str, positions: np.ndarray, radii: np.ndarray | None):
    """Loose vertices with a `radius` point attribute made into a point cloud by Geometry Nodes, as
    users make them (radii None: a point cloud without a radius attribute)."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(np.asarray(positions, dtype=np.float64).tolist(), [], [])
    if radii is not None:
        attribute = mesh.attributes.new("radius", "FLOAT", "POINT")
        attribute.data.foreach_set("value", np.asarray(radii, np.float32))
    ob = link(scene, name, mesh)
    ob.modifiers.new("Points", "NODES").node_group = _points_tree(name, radii is not None)
    return ob


def points_varying(scene):
    """400 points over the view, radii uniform in 0.0001-0.05 (median 0.025), orthographic: the issue's
    cloud (a pixel is 0.017 units: radii of 0.006-3 pixels)."""
    rng = np.random.default_rng(1)
    positions = np.column_stack([rng.uniform(-1.0, 1.0, (400, 2)), np.zeros(400)])
    points_object(scene, "Points", positions, rng.uniform(0.0001, 0.05, 400))
    ortho_camera(scene, POINTS_SCALE, (0.0, 0.0, 5.0))
    one_sample(scene, POINTS_SIZE)


def points_perspective(scene):
    """200 points of radii 0.01-0.08 in a rotated, non-uniformly scaled and mirrored object seen by a
    perspective camera from the side: each point faces the eye, its size from the object's matrix."""
    rng = np.random.default_rng(2)
    positions = rng.uniform(-0.8, 0.8, (200, 3))
    ob = points_object(scene, "Points", positions, rng.uniform(0.01, 0.08, 200))
    ob.rotation_euler, ob.scale = (0.3, 0.2, 0.5), (-1.3, 0.8, 1.1)
    data = bpy.data.cameras.new("PointsCamera")
    data.lens = 35.0
    camera = link(scene, "PointsCamera", data)
    camera.location, camera.rotation_euler = (0.0, -4.0, 1.5), (math.radians(70.0), 0.0, 0.0)
    scene.camera = camera
    one_sample(scene, POINTS_SIZE)


def points_default_radius(scene):
    """A point cloud without a radius attribute: Blender's 0.01."""
    rng = np.random.default_rng(3)
    positions = np.column_stack([rng.uniform(-0.2, 0.2, (50, 2)), np.zeros(50)])
    points_object(scene, "Points", positions, None)
    ortho_camera(scene, 0.5, (0.0, 0.0, 5.0))
    one_sample(scene, POINTS_SIZE)


POINT_CASES = {"points varying": points_varying, "points perspective": points_perspective,
               "points default radius": points_default_radius}


# --- Backface Culling, Show Backface ----------------------------------------------------------------

def _plane(scene, name: str, z: float, facing_up: bool, material, half: float = 1.0):
    corners = [(-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z)]
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(corners if facing_up else corners[::-1], [], [(0, 1, 2, 3)])
    mesh.materials.append(material)
    return link(scene, name, mesh)


def yellow(name: str = "Yellow", culling: bool = False):
    material, _, _, principled, _ = material_cases.node_material(name)
    principled.inputs["Base Color"].default_value = (0.9, 0.9, 0.1, 1.0)
    material.use_backface_culling = culling
    return material


def backface(scene, culling: bool, facing_up: bool, mirrored: bool = False):
    """A yellow plane under the camera, facing it (up) or away, its material's Backface Culling on or
    off; mirrored: the object's X scale is -1 (its faces are seen from the side its normals give)."""
    material_cases.base_scene(scene).hide_render = True
    ob = _plane(scene, "Sheet", 0.0, facing_up, yellow(culling=culling), half=0.6)
    if mirrored:
        ob.scale.x = -1.0
    one_sample(scene, 32)


def show_backface_sphere(scene, show_backface: bool):
    """A Blended sphere emitting 1 with coverage 0.5 (Mix Shader of Transparent and Emission) over the
    transparent film, Show Backface on (both layers blend: 0.75) or off (the nearest alone: 0.5)."""
    material_cases.base_scene(scene).hide_render = True
    material, nodes, links, _, output = material_cases.node_material("HalfGlow")
    emission, transparent = nodes.new("ShaderNodeEmission"), nodes.new("ShaderNodeBsdfTransparent")
    mix = nodes.new("ShaderNodeMixShader")
    mix.inputs["Fac"].default_value = 0.5
    links.new(transparent.outputs[0], mix.inputs[1])
    links.new(emission.outputs[0], mix.inputs[2])
    links.new(mix.outputs[0], output.inputs["Surface"])
    material.surface_render_method = "BLENDED"
    material.use_transparency_overlap = show_backface
    import bmesh

    mesh = bpy.data.meshes.new("Bubble")
    bm = bmesh.new()
    bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=0.8)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(material)
    link(scene, "Bubble", mesh)
    one_sample(scene, 32)


def centre(image: np.ndarray, half: int = 4) -> list:
    """RGBA mean of the central (2 half)^2 pixels."""
    h, w = image.shape[:2]
    return image[h // 2 - half:h // 2 + half, w // 2 - half:w // 2 + half].reshape(-1, 4).mean(axis=0).tolist()


def shadow_culling(scene, culling: bool):
    """A white floor and, 0.5 above it, a square facing down (away from the sun), hidden from the camera,
    its material's Shadow Backface Culling on or off; the sun straight above, shadows on."""
    floor = material_cases.base_scene(scene)
    floor.data.materials.append(yellow("Floor"))
    floor.data.materials[0].node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (1, 1, 1, 1)
    sheet = _plane(scene, "Roof", 0.5, False, yellow("Roof"), half=0.5)
    sheet.data.materials[0].use_backface_culling_shadow = culling
    sheet.visible_camera = False
    next(o for o in scene.objects if o.type == "LIGHT").data.use_shadow = True
    one_sample(scene, 32)
    scene.render.film_transparent = False


# --- Material Override ------------------------------------------------------------------------------

def material_override(scene):
    """Three planes side by side (red, blue and one without material slots) under the view layer's
    Material Override, a green Principled."""
    material_cases.base_scene(scene).hide_render = True
    for name, x, color in (("Left", -0.66, (1.0, 0.0, 0.0, 1.0)), ("Middle", 0.0, None),
                           ("Right", 0.66, (0.0, 0.0, 1.0, 1.0))):
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata([(x - 0.3, -0.9, 0), (x + 0.3, -0.9, 0), (x + 0.3, 0.9, 0), (x - 0.3, 0.9, 0)], [],
                         [(0, 1, 2, 3)])
        if color is not None:
            material, _, _, principled, _ = material_cases.node_material(name)
            principled.inputs["Base Color"].default_value = color
            mesh.materials.append(material)
        link(scene, name, mesh)
    override, _, _, principled, _ = material_cases.node_material("Override green")
    principled.inputs["Base Color"].default_value = (0.1, 0.8, 0.2, 1.0)
    scene.view_layers[0].material_override = override
    one_sample(scene, 48)


def thirds(image: np.ndarray) -> list:
    """RGBA means of the centres of the three planes of material_override (columns 8, 24 and 40 of 48)."""
    rows = image[16:32]
    return [rows[:, c - 3:c + 3].reshape(-1, 4).mean(axis=0).tolist() for c in (8, 24, 40)]


# --- volumes ----------------------------------------------------------------------------------------

def volume_material(name: str = "Fog", density: float = 1.0):
    """A material with only a Volume output (Principled Volume), as Blender's fog presets make one."""
    material, nodes, links, principled, output = material_cases.node_material(name)
    nodes.remove(principled)
    volume = nodes.new("ShaderNodeVolumePrincipled")
    volume.inputs["Density"].default_value = density
    links.new(volume.outputs[0], output.inputs["Volume"])
    return material


def _cube(scene, name: str, half: float, material):
    import bmesh

    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=2.0 * half)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(material)
    return link(scene, name, mesh)


def volume_cube(scene):
    """A cube of volume-only material in the middle of the view, over the transparent film."""
    material_cases.base_scene(scene).hide_render = True
    _cube(scene, "FogCube", 0.4, volume_material())
    one_sample(scene, 32)


def fog_box(scene):
    """The lit plane inside a 2.4 m box of thin volume-only fog, the camera 0.8 m above its top: the shot
    seen through the fog."""
    plane = material_cases.base_scene(scene)
    material, _, _, principled, _ = material_cases.node_material("White")
    principled.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    plane.data.materials.append(material)
    _cube(scene, "FogBox", 1.2, volume_material("Haze", 0.3))
    one_sample(scene, 32)
    scene.render.film_transparent = False


def mesh_to_volume(scene):
    """A cube made a volume by Geometry Nodes (Mesh to Volume), its material volume-only."""
    material_cases.base_scene(scene).hide_render = True
    ob = _cube(scene, "Cloud", 0.4, volume_material("Cloud fog"))
    tree, group_in, group_out = geometry_nodes_tree("ToVolume")
    to_volume = tree.nodes.new("GeometryNodeMeshToVolume")
    set_material = tree.nodes.new("GeometryNodeSetMaterial")
    set_material.inputs["Material"].default_value = ob.data.materials[0]
    tree.links.new(group_in.outputs[0], to_volume.inputs["Mesh"])
    tree.links.new(to_volume.outputs[0], set_material.inputs["Geometry"])
    tree.links.new(set_material.outputs["Geometry"], group_out.inputs[0])
    ob.modifiers.new("ToVolume", "NODES").node_group = tree
    one_sample(scene, 32)


# --- particle hair, a missing image ----------------------------------------------------------------

def particle_hair(scene):
    """A 1 m plane with 300 hair strands 0.6 m long (a Particle System of type Hair), seen from the side."""
    mesh = bpy.data.meshes.new("Furry")
    mesh.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)], [], [(0, 1, 2, 3)])
    ob = link(scene, "Furry", mesh)
    modifier = ob.modifiers.new("Fur", "PARTICLE_SYSTEM")
    settings = modifier.particle_system.settings
    settings.type, settings.count, settings.hair_length = "HAIR", 300, 0.6
    modifier.particle_system.name = "Fur"
    ortho_camera(scene, 1.6, (0.0, -5.0, 0.3), (math.radians(90.0), 0.0, 0.0))
    one_sample(scene, 64)


def missing_image(scene, folder):
    """The lit plane whose Principled Base Color is an Image Texture of a file that is not there."""
    plane = material_cases.base_scene(scene)
    material, nodes, links, principled, _ = material_cases.node_material("Lost texture")
    node = nodes.new("ShaderNodeTexImage")
    image = bpy.data.images.new("Lost", 4, 4)
    image.source, image.filepath = "FILE", str(folder / "not_there.png")
    node.image = image
    links.new(node.outputs["Color"], principled.inputs["Base Color"])
    plane.data.materials.append(material)
    one_sample(scene, 32)
    scene.render.film_transparent = False


# --- view layer options -----------------------------------------------------------------------------

def _lit_plane(scene, color=(0.8, 0.8, 0.8, 1.0)):
    plane = material_cases.base_scene(scene)
    material, _, _, principled, _ = material_cases.node_material("Plain")
    principled.inputs["Base Color"].default_value = color
    plane.data.materials.append(material)
    plane.scale = (0.5, 0.5, 1.0)  # the middle half of the view; the World around it
    one_sample(scene, 32)
    scene.render.film_transparent = False
    return plane


def world_override(scene):
    """The lit plane in a black World, the view layer's World Override a red one (strength 1)."""
    _lit_plane(scene)
    red = bpy.data.worlds.new("Red world")
    if red.node_tree is None:
        red.use_nodes = True
    red.node_tree.nodes["Background"].inputs["Color"].default_value = (0.6, 0.1, 0.1, 1.0)
    red.color = (0.6, 0.1, 0.1)
    scene.view_layers[0].world_override = red


def no_sky(scene):
    """The lit plane in a grey World, the view layer's Sky (Filter > Environment) off."""
    _lit_plane(scene)
    scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.3, 0.3, 1.0)
    scene.world.color = (0.3, 0.3, 0.3)
    scene.view_layers[0].use_sky = False


def no_surfaces(scene):
    """The lit plane in a grey World, the view layer's Surfaces (Filter > Surfaces) off."""
    _lit_plane(scene)
    scene.world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.3, 0.3, 0.3, 1.0)
    scene.world.color = (0.3, 0.3, 0.3)
    scene.view_layers[0].use_solid = False


def corner_and_centre(image: np.ndarray) -> list:
    """RGBA of the corner (the World) and of the centre (the plane)."""
    return [image[:4, :4].reshape(-1, 4).mean(axis=0).tolist(), centre(image)]


def default_principled(scene):
    """The lit plane with a new material's Principled as Blender makes it (Roughness 0.5, Specular IOR Level
    0.5) under the sun as Blender makes it (Specular 1): what EEVEE's highlight of a sun straight above,
    seen from straight above, makes of the diffuse 0.8 that ours draws."""
    plane = material_cases.base_scene(scene)
    next(o for o in scene.objects if o.type == "LIGHT").data.specular_factor = 1.0
    material = bpy.data.materials.new("Default")
    if material.node_tree is None or not material.node_tree.nodes:
        material.use_nodes = True
    plane.data.materials.append(material)
    one_sample(scene, 32)
    scene.render.film_transparent = False
