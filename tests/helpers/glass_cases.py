"""Glass before a wall: a clear Principled glass pane (Transmission Weight 1, Roughness 0) in front of a
red emissive wall that fills the view, under a grey uniform World; an orthographic camera straight at
them. What the pane shows is the question: the World (EEVEE by default, and ours) or the wall behind
(Cycles; EEVEE with Ray Tracing and the material's Raytraced Transmission). Shared by benchmarks/eevee_glass.py (EEVEE's and Cycles'
numbers, into tests/data/eevee_glass.json) and tests/effects/test_glass.py (ours against them)."""

from __future__ import annotations

import math

import bpy

from .scenes import link, new_world, ortho_camera

SIZE = 32
DATA = "eevee_glass.json"
WORLD_GREY = 0.5
WALL_RED = (1.0, 0.0, 0.0, 1.0)


def _pane(scene, name, half, y, look):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-half, 0.0, -half), (half, 0.0, -half), (half, 0.0, half), (-half, 0.0, half)], [],
                     [(0, 1, 2, 3)])
    mesh.materials.append(look)
    ob = link(scene, name, mesh)
    ob.location = (0.0, y, 0.0)
    return ob


def build(scene) -> None:
    """The case in `scene` (empty): the wall at y = 3, the pane at y = 0, the camera at y = -5 looking +y."""
    wall = bpy.data.materials.new("Wall")
    wall.use_nodes = True
    bsdf = wall.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Base Color"].default_value = WALL_RED
    bsdf.inputs["Emission Color"].default_value = WALL_RED
    bsdf.inputs["Emission Strength"].default_value = 1.0
    glass = bpy.data.materials.new("Glass")
    glass.use_nodes = True
    bsdf = glass.node_tree.nodes["Principled BSDF"]
    bsdf.inputs["Transmission Weight"].default_value = 1.0
    bsdf.inputs["Roughness"].default_value = 0.0
    _pane(scene, "Wall", 4.0, 3.0, wall)
    _pane(scene, "Pane", 0.6, 0.0, glass)
    ortho_camera(scene, 2.0, location=(0.0, -5.0, 0.0), rotation=(math.pi / 2.0, 0.0, 0.0))
    world = new_world("Grey")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (WORLD_GREY, WORLD_GREY, WORLD_GREY, 1.0)
    scene.world = world
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"


def through_pane(image):
    """The mean rgb seen through the middle of the pane (its middle half), and of the wall beside it."""
    quarter = SIZE // 4
    middle = image[SIZE // 2 - quarter // 2:SIZE // 2 + quarter // 2, SIZE // 2 - quarter // 2:SIZE // 2 + quarter // 2]
    corner = image[:3, :3]
    return [float(v) for v in middle[..., :3].reshape(-1, 3).mean(axis=0)], \
        [float(v) for v in corner[..., :3].reshape(-1, 3).mean(axis=0)]
