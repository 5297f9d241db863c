"""The depth-precision sweep shared by tests/draw/test_depth_precision.py and benchmarks/workbench_depth.py:
a red plane in front of a green one, `gap` apart, `distance` from a perspective camera with clip
start/end, looking along +Y or -Z, drawn in either order; the share of pixels that show the front
plane (1.0: right everywhere)."""

from __future__ import annotations

import itertools
import math

import bpy
import numpy as np
from mathutils import Euler
from shaderdemo_addon.blender.demos import set_material_color

CLIP_STARTS = (1e-5, 1e-3, 0.1)
CLIP_ENDS = (100.0, 1000.0, 1e6)
DISTANCES = (1.0, 10.0, 60.0, 1000.0)
GAPS = (0.001, 0.02, 0.1)  # 0.1 cm, 2 cm, 10 cm
ORDERS = ("front_first", "back_first")
DIRECTIONS = ("+Y", "-Z", "oblique")
ROTATIONS = {"+Y": (math.pi / 2, 0.0, 0.0), "-Z": (0.0, 0.0, 0.0), "oblique": (1.1, 0.3, 0.7)}  # Euler XYZ
EYE = (1.3, -0.7, 0.4)  # a camera somewhere, as a user's is
SIZE = 16
RED, GREEN = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0)


def cases() -> list[tuple]:
    """(clip_start, clip_end, distance, gap, order, direction), the back plane inside the clip range."""
    return [case for case in itertools.product(CLIP_STARTS, CLIP_ENDS, DISTANCES, GAPS, ORDERS, DIRECTIONS)
            if case[2] + case[3] < case[1]]


def key(case) -> str:
    start, end, distance, gap, order, direction = case
    return f"{start:g}|{end:g}|{distance:g}|{gap:g}|{order}|{direction}"


def build(scene) -> None:
    """The camera and two one-face planes ('First' is drawn first), Workbench set to flat material colour."""
    camera = bpy.data.objects.new("DepthCamera", bpy.data.cameras.new("DepthCamera"))
    scene.collection.objects.link(camera)
    scene.camera = camera
    for name in ("First", "Second"):
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
        mesh.materials.append(bpy.data.materials.new(name))
        ob = bpy.data.objects.new(name, mesh)
        ob.shaderdemo.shading_model = "UNLIT"  # the material colour as it is (Workbench: Flat)
        scene.collection.objects.link(ob)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.display.shading.light = "FLAT"
    scene.display.shading.color_type = "MATERIAL"


def set_case(scene, case) -> None:
    start, end, distance, gap, order, direction = case
    camera = scene.camera
    camera.data.clip_start, camera.data.clip_end = start, end
    rotation = ROTATIONS[direction]
    axis = -np.array(Euler(rotation).to_matrix().col[2])  # the camera looks along its -Z
    camera.location, camera.rotation_euler = EYE, rotation
    first, second = bpy.data.objects["First"], bpy.data.objects["Second"]
    front, back = (first, second) if order == "front_first" else (second, first)
    for ob, along, color in ((front, distance, RED), (back, distance + gap, GREEN)):
        ob.location = tuple(np.array(EYE) + axis * along)
        ob.rotation_euler = rotation  # facing the camera
        ob.scale = (distance, distance, 1.0)  # 2 x distance wide: fills the 40-degree view
        set_material_color(ob.data.materials[0], color)  # Base Color and Viewport Display (Workbench's)


def separation_in_ulps(case) -> float:
    """The two planes' depth difference (float64, standard OpenGL depth of the camera's clip range) in
    units of float32's spacing at the back plane's depth: below ~0.5 no 32-bit depth can tell them apart."""
    start, end, distance, gap = case[:4]

    def depth(z: float) -> float:
        return end / (end - start) * (1.0 - start / z)

    return (depth(distance + gap) - depth(distance)) / float(np.spacing(np.float32(depth(distance + gap))))


def front_share(image: np.ndarray) -> float:
    """Share of pixels showing the front (red) plane."""
    return float((image[..., 0] > image[..., 1]).mean())
