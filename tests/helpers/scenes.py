"""Small builders of real Blender objects for the tests."""

from __future__ import annotations

import bmesh
import bpy

from shaderdemo_addon.blender import demos
from shaderdemo_addon.blender.demos import add_mesh, add_sun
import numpy as np
from mathutils import Euler

BACKGROUND = np.array([0.1, 0.2, 0.3, 1.0])


def link(scene, name, data):
    ob = bpy.data.objects.new(name, data)
    scene.collection.objects.link(ob)
    return ob


def ortho_camera(scene, scale=2.4, location=(0.0, 0.0, 10.0), rotation=(0.0, 0.0, 0.0)):
    """Orthographic camera; at rotation 0 it looks down world -Z with +Y up."""
    data = bpy.data.cameras.new("TestCamera")
    data.type = "ORTHO"
    data.ortho_scale = scale
    camera = link(scene, "TestCamera", data)
    camera.location = location
    camera.rotation_euler = rotation
    scene.camera = camera
    return camera


def material(name, color):
    """A material of `color` (its Principled Base Color where it has nodes, and its Viewport Display)."""
    return demos.new_material(name, color)


def mesh_object(scene, name, build, color=(0.8, 0.8, 0.8, 1.0), smooth=True):
    """The add-on's own demo builder, smooth-shaded unless asked otherwise."""
    return add_mesh(scene, name, build, color, smooth)


def sphere(scene, name="Sphere", radius=1.0, segments=128, rings=64, **kwargs):
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_uvsphere(
        bm, u_segments=segments, v_segments=rings, radius=radius, calc_uvs=True), **kwargs)


def cube(scene, name="Cube", size=1.0, **kwargs):
    kwargs.setdefault("smooth", False)
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_cube(bm, size=size, calc_uvs=True), **kwargs)


def sun(scene, name, color, direction_to_light, strength=1.0, shadow=False, angle=0.0):
    """A sun; shadows off unless asked (Blender's default is on) and hard unless given an Angle (Blender's
    default 0.526 degrees is a soft shadow), so tests run only what they test."""
    ob = add_sun(scene, name, color, direction_to_light, strength, shadow)
    ob.data.angle = angle
    return ob


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def ortho_pixel_centres(width, height, scale):
    """World x, y of each pixel centre for ortho_camera() at rotation 0 (row 0 at the top)."""
    aspect = width / height
    half_w = scale / 2 if aspect >= 1 else scale / 2 * aspect
    half_h = half_w / aspect
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * half_w
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * half_h
    return np.meshgrid(xs, ys)


def bmesh_object(scene, name: str, build, location=(0.0, 0.0, 0.0)):
    """A mesh object `build(bm)` makes, linked to `scene`, without a material (Blender's default surface),
    as Add > Mesh makes one."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    build(bm)
    bm.to_mesh(mesh)
    bm.free()
    ob = link(scene, name, mesh)
    ob.location = location
    return ob


def floor(scene, half=3.0, name="Floor"):
    """A white flat-shaded square of 2 * half on the XY plane (one quad)."""
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=half),
                       color=(1.0, 1.0, 1.0, 1.0), smooth=False)


def in_blender_units(scene):
    """`scene` in the Blender light units with the World's background (EEVEE's comparisons); returns it."""
    scene.shaderdemo.light_units = "BLENDER"
    scene.shaderdemo.use_background_override = False
    return scene


def new_world(name: str):
    """A new World with its nodes (4.x: a new World has none until asked for them; 5.0 always has)."""
    world = bpy.data.worlds.new(name)
    if world.node_tree is None:
        world.use_nodes = True
    return world


def black_world(scene, name: str):
    """A black World (colour and Background) as `scene`'s: no ambient light, the EEVEE comparisons' own."""
    world = new_world(name)
    world.color = (0.0, 0.0, 0.0)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    scene.world = world
    return world


def remove_light(ob) -> None:
    """Remove a light object and its light datablock."""
    data = ob.data
    bpy.data.objects.remove(ob)
    bpy.data.lights.remove(data)


__all__ = ["BACKGROUND", "Euler", "cube", "floor", "in_blender_units", "link", "material", "mesh_object",
           "ortho_camera", "ortho_pixel_centres", "remove_light", "sphere", "sun", "unit"]


def geometry_nodes_tree(name: str):
    """A Geometry Nodes group with a Geometry input and output, as a modifier's tree needs: (tree, its Group
    Input node, its Group Output node)."""
    tree = bpy.data.node_groups.new(name, "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    return tree, tree.nodes.new("NodeGroupInput"), tree.nodes.new("NodeGroupOutput")
