"""A Geometry Nodes scene of many instances of one mesh, built as a user builds it (Instance on Points of
an Object Info), for the instanced draws (draw/instancing.py) against the per-object ones: a grid of
two-material icospheres (one material with Backface Culling), randomly turned, one of them mirrored
(Scale Instances by -1 in X), a second instancer of Cel-shaded cubes of another material, a floor, a shadowed sun,
a sun linked to the cubes alone (light linking) and a spot whose range reaches only some instances (their
light lists differ), hull outlines on the spheres."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from helpers.scenes import floor, geometry_nodes_tree, link, material, ortho_camera, sun

GRID = 10  # 10 x 10 spheres: more than one object chunk (frame_data.object_chunk_size)
MIRRORED = 5  # the point index whose instance is scaled by -1 in X


def instance_tree(name: str, instanced, mirrored: int | None = None, seed: int = 0):
    """Geometry Nodes: an instance of `instanced` (Object Info, As Instance) on each of the object's points,
    turned by a random rotation; the instance of point `mirrored` scaled by (-1, 1, 1)."""
    tree, group_in, group_out = geometry_nodes_tree(name)
    info = tree.nodes.new("GeometryNodeObjectInfo")
    info.inputs["Object"].default_value = instanced
    info.inputs["As Instance"].default_value = True
    on_points = tree.nodes.new("GeometryNodeInstanceOnPoints")
    tree.links.new(group_in.outputs[0], on_points.inputs["Points"])
    tree.links.new(info.outputs["Geometry"], on_points.inputs["Instance"])
    turn = tree.nodes.new("FunctionNodeRandomValue")
    turn.data_type = "FLOAT_VECTOR"
    turn.inputs["Max"].default_value = (6.2832, 6.2832, 6.2832)
    turn.inputs["Seed"].default_value = seed
    tree.links.new(turn.outputs["Value"], on_points.inputs["Rotation"])
    last = on_points.outputs["Instances"]
    if mirrored is not None:
        index, compare = tree.nodes.new("GeometryNodeInputIndex"), tree.nodes.new("FunctionNodeCompare")
        compare.data_type, compare.operation = "INT", "EQUAL"
        compare.inputs[3].default_value = mirrored  # B (INT)
        tree.links.new(index.outputs[0], compare.inputs[2])  # A (INT)
        scale = tree.nodes.new("GeometryNodeScaleInstances")
        scale.inputs["Scale"].default_value = (-1.0, 1.0, 1.0)
        tree.links.new(last, scale.inputs["Instances"])
        tree.links.new(compare.outputs[0], scale.inputs["Selection"])
        last = scale.outputs["Instances"]
    tree.links.new(last, group_out.inputs[0])
    return tree


def points_mesh(name: str, positions) -> bpy.types.Mesh:
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(map(float, p)) for p in positions], [], [])
    return mesh


def instanced_scene(scene):
    """The scene of the module docstring in `scene` (ortho camera from above, 12 m across)."""
    ortho_camera(scene, 12.0)
    ground = floor(scene, 6.0)
    ground.location.z = -0.6
    mesh = bpy.data.meshes.new("Ico")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=1, radius=0.35)
    for face in bm.faces:
        face.material_index = face.index % 2
    bm.to_mesh(mesh)
    bm.free()
    red, green = material("Red", (0.9, 0.2, 0.1, 1.0)), material("Green", (0.2, 0.8, 0.3, 1.0))
    red.use_backface_culling = True
    mesh.materials.append(red)
    mesh.materials.append(green)
    ico = link(scene, "Ico", mesh)
    ico.hide_render = True  # only its instances are drawn
    ico.shaderdemo.outline.enabled, ico.shaderdemo.outline.width = True, 0.04
    ico.pass_index = 3
    xs, ys = np.meshgrid(np.linspace(-4.5, 4.5, GRID), np.linspace(-4.5, 4.5, GRID))
    spheres = link(scene, "Spheres", points_mesh("SpherePoints", np.stack([xs.ravel(), ys.ravel(), 0 * xs.ravel()], 1)))
    spheres.modifiers.new("Instances", "NODES").node_group = instance_tree("SphereInstances", ico, MIRRORED)
    cube_mesh = bpy.data.meshes.new("Box")
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.4)
    bm.to_mesh(cube_mesh)
    bm.free()
    cube_mesh.materials.append(material("Blue", (0.2, 0.3, 0.9, 1.0)))
    box = link(scene, "Box", cube_mesh)
    box.hide_render = True
    box.pass_index = 7
    box.shaderdemo.shading_model = "CEL"  # the cel family's pass draws instances too
    boxes = link(scene, "Boxes", points_mesh("BoxPoints", [(x + 0.5, 5.2, 0.0) for x in np.linspace(-5, 4, 8)]))
    boxes.modifiers.new("Instances", "NODES").node_group = instance_tree("BoxInstances", box, seed=3)
    sun(scene, "Key", (1.0, 0.95, 0.9), (0.4, -0.5, 1.0), shadow=True)
    rim = sun(scene, "Rim", (0.9, 0.3, 0.8), (-0.6, 0.4, 0.8))
    receivers = bpy.data.collections.new("RimReceivers")  # light linking: the boxes' instances alone
    receivers.objects.link(box)
    rim.light_linking.receiver_collection = receivers
    spot = bpy.data.lights.new("Spot", "SPOT")
    spot.energy, spot.color, spot.spot_size = 400.0, (0.3, 0.5, 1.0), 1.2
    spot.use_custom_distance, spot.cutoff_distance = True, 4.0  # reaches only the spheres near it
    spot_ob = link(scene, "Spot", spot)
    spot_ob.location = (2.5, 2.5, 3.0)
    return scene
