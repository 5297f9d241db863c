"""What the frame draws of a user's objects, and stats that say so truly, through F12: point clouds in
the shape Blender's own engines draw them (a camera-facing square of diagonal 2 x radius) in their
material's colour, hair skipped with a note, a metaball family drawn once without notes for its
members, local lights counted as drawn and as present."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.scenes import BACKGROUND, geometry_nodes_tree, link, material, ortho_camera
from helpers.renders import render_to_exr

SIZE, SCALE = 96, 3.0  # pixels, ortho scale: 1/32 world unit per pixel


def pixel_world(size: int = SIZE, scale: float = SCALE) -> tuple[np.ndarray, np.ndarray]:
    """World x, y of each pixel centre (row 0 at the top) for ortho_camera(scale) looking down -Z."""
    centres = ((np.arange(size) + 0.5) / size - 0.5) * scale
    return np.meshgrid(centres, -centres)


def points_object(scene, name: str, points, radius: float, color):
    """A mesh of loose vertices made into points by Geometry Nodes (Mesh to Points), as users make them."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(points, [], [])
    mesh.materials.append(material(name, color))
    ob = link(scene, name, mesh)
    tree, group_in, group_out = geometry_nodes_tree(name)
    to_points = tree.nodes.new("GeometryNodeMeshToPoints")
    to_points.inputs["Radius"].default_value = radius
    set_material = tree.nodes.new("GeometryNodeSetMaterial")  # points carry no material of the mesh's
    set_material.inputs["Material"].default_value = mesh.materials[0]
    tree.links.new(group_in.outputs[0], to_points.inputs["Mesh"])
    tree.links.new(to_points.outputs["Points"], set_material.inputs["Geometry"])
    tree.links.new(set_material.outputs["Geometry"], group_out.inputs[0])
    ob.modifiers.new("Points", "NODES").node_group = tree
    ob.shaderdemo.shading_model = "UNLIT"  # its material colour exactly
    return ob


def test_point_clouds_are_drawn_as_blenders_own_engines_draw_them(addon, scene, tmp_path):
    """Each point a half octahedron facing the camera, as Workbench and EEVEE draw it: a square of
    diagonal 2 x radius on the screen's axes (|dx| + |dy| < r), in its material's colour."""
    ortho_camera(scene, SCALE)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    centres = [(-0.6, 0.4, 0.0), (0.7, -0.3, 0.2)]
    points_object(scene, "Points", centres, 0.3, (0.9, 0.2, 0.1, 1.0))
    image = render_to_exr(scene, tmp_path / "points.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert stats["objects"] == 1 and not stats["skipped"]
    x, y = pixel_world()
    distance = np.min([np.abs(x - cx) + np.abs(y - cy) for cx, cy, _ in centres], axis=0)  # L1: the square
    inside, outside = distance < 0.3 - 1e-3, distance > 0.3 + 1e-3
    assert np.abs(image[inside] - [0.9, 0.2, 0.1, 1.0]).max() <= 1e-6
    assert np.abs(image[outside] - BACKGROUND).max() <= 1e-6
    drawn = np.all(np.abs(image - [0.9, 0.2, 0.1, 1.0]) <= 1e-6, axis=-1)
    assert abs(drawn.mean() - 2 * 2 * 0.3 ** 2 / SCALE ** 2) < 0.03 * drawn.mean()  # two squares of area 2 r^2
    assert stats["triangles"] == 2 * 4  # four triangles a point


def test_hair_is_skipped_with_a_note(addon, scene, tmp_path):
    ortho_camera(scene, SCALE)
    if not hasattr(bpy.data, "hair_curves"):
        pytest.skip("no hair curves data API in this Blender")
    link(scene, "Hair", bpy.data.hair_curves.new("Hair"))
    render_to_exr(scene, tmp_path / "hair.exr", as_active=True)
    notes = addon.last_frame_stats()["skipped"]
    assert [s["object"] for s in notes] == ["Hair"] and "hair" in notes[0]["reason"]


def test_a_metaball_family_is_one_object_without_notes(addon, scene, tmp_path):
    ortho_camera(scene, SCALE)
    for name, x in (("Ball", -0.3), ("Ball.001", 0.3)):
        data = bpy.data.metaballs.new(name)
        data.elements.new().radius = 0.5
        link(scene, name, data).location.x = x
    image = render_to_exr(scene, tmp_path / "meta.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert stats["skipped"] == [] and stats["objects"] == 1
    covered = np.any(np.abs(image - BACKGROUND) > 1e-3, axis=-1)
    x, _ = pixel_world()
    assert covered[x > 0.35].any() and covered[x < -0.35].any()  # both members are in the one mesh


def test_local_lights_drawn_and_present(addon, scene, tmp_path):
    ortho_camera(scene, SCALE)
    link(scene, "Plane", bpy.data.meshes.new("Plane")).data.from_pydata(
        [(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    for i in range(20):
        light = link(scene, f"Point{i}", bpy.data.lights.new(f"Point{i}", "POINT"))
        light.location = (0.1 * i - 1.0, 0.0, 1.0)
    render_to_exr(scene, tmp_path / "lights.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert stats["local_lights"] == 16 and stats["local_lights_present"] == 20
    assert any("only the first 16" in w for w in stats["warnings"])
