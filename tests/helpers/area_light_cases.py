"""The area-light cases: one area light over light_unit_cases' white plane (its value at the origin, a 1 cm
orthographic view), a Principled sphere under an area light (principled_cases' means: the inner disc and
the quadrant facing the light), and a box between an area light and the floor (the value in its shadow and
a 64 px view of the floor around it). Shared by benchmarks/eevee_area_lights.py (EEVEE's numbers, once,
into tests/data/eevee_area_lights.json) and tests/scene/test_area_lights.py (ours against them); and a
white floor under an area light with its float64 reference (the GPU tests and the fuzz)."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
from mathutils import Vector

from . import principled_cases
from .light_unit_cases import white_diffuse
from .scenes import (black_world, bmesh_object, in_blender_units, link, ortho_camera, ortho_pixel_centres,
                     remove_light, unit)

from shaderdemo_addon.effects.lit import shade_reference
from shaderdemo_addon.scene import area_lights
from shaderdemo_addon.scene.lights import LocalLight

POWER = 1000.0  # W
SHADOW_SIZE = 64  # px, the shadowed floor's view
SHADOW_SCALE = 4.0  # m across
SHADOW_LIGHT_HEIGHT, SHADOW_BOX_HEIGHT, SHADOW_LIGHT_SIZE = 3.0, 1.5, 1.0


def _floor(shape, size, size_y, height, tilt=0.0, spread=180.0, facing=True, shift=0.0, label=None) -> dict:
    case = dict(shape=shape, size=size, size_y=size_y, height=height, tilt=tilt, spread=spread, facing=facing,
                shift=shift)
    sizes = f"{size:g}" if shape in ("SQUARE", "DISK") else f"{size:g} x {size_y:g}"
    case["label"] = label or (f"{shape.lower()} {sizes} m at {height:g} m, {tilt:g} deg"
                              + (f", spread {spread:g} deg" if spread != 180.0 else ""))
    return case


def floor_cases() -> list[dict]:
    """The diffuse floor sweep: shape x size x distance x tilt, spread, and the hard cases."""
    out = []
    for shape, size, size_y in (("SQUARE", 1.0, 1.0), ("RECTANGLE", 2.0, 0.5), ("DISK", 1.0, 1.0),
                                ("ELLIPSE", 2.0, 0.5), ("SQUARE", 4.0, 4.0)):
        for height in (1.0, 3.0):
            for tilt in (0.0, 45.0):
                out.append(_floor(shape, size, size_y, height, tilt))
    out += [_floor("SQUARE", 2.0, 2.0, 1.0, spread=spread) for spread in (90.0, 10.0)]
    out += [
        _floor("SQUARE", 0.0, 0.0, 3.0, label="square of size 0 at 3 m"),
        _floor("SQUARE", 0.01, 0.01, 3.0, label="square 0.01 m at 3 m"),
        _floor("SQUARE", 100.0, 100.0, 1.0, label="square 100 m at 1 m"),
        _floor("ELLIPSE", 2.0, 0.0, 1.0, label="ellipse 2 x 0 m at 1 m"),
        _floor("SQUARE", 2.0, 2.0, 0.5, tilt=75.0, label="square 2 m at 0.5 m, 75 deg (partly below the horizon)"),
        _floor("RECTANGLE", 3.0, 1.0, 1.0, tilt=80.0, shift=0.8, label="rectangle 3 x 1 m, grazing, crossing the horizon"),
        _floor("SQUARE", 1.0, 1.0, 1.0, facing=False, label="square 1 m at 1 m, facing away"),
    ]
    return out


def add_area_light(scene, case: dict, name: str = "Area"):
    """The case's light: `height` from the origin along the direction `tilt` degrees off the normal (about
    Y), facing the origin, then moved `shift` m along +X (so a tilted light dips below the plane);
    facing=False turns it to face away."""
    data = bpy.data.lights.new(name, "AREA")
    data.energy = case.get("power", POWER)
    data.shape, data.size, data.size_y = case["shape"], case["size"], case["size_y"]
    data.spread = math.radians(case["spread"])
    data.use_shadow = case.get("use_shadow", False)
    data.specular_factor = case.get("specular_factor", 0.0)
    ob = link(scene, name, data)
    tilt = math.radians(case["tilt"])
    towards = Vector((math.sin(tilt), 0.0, math.cos(tilt)))
    ob.location = towards * case["height"] + Vector((case["shift"], 0.0, 0.0))
    ob.rotation_euler = (-towards if case["facing"] else towards).to_track_quat("-Z", "Y").to_euler()
    return ob


# --- the GPU against the float64 reference (tests/effects/test_area_lights.py, tests/core/test_fuzz.py) ------

FLOOR_SIZE, FLOOR_SCALE = 64, 8.0  # px, m across


def area_light(scene, shape="SQUARE", size=1.0, size_y=0.5, location=(0.5, 0.3, 2.0), aim_at=(0.2, 0.0, 0.0),
               power=300.0, color=(1.0, 0.9, 0.8), scale=(1.0, 1.0, 1.0), distance=None, diffuse=1.0, roll=0.3):
    data = bpy.data.lights.new("TestArea", "AREA")
    data.use_shadow = False
    data.energy, data.color, data.shape, data.size, data.size_y = power, color, shape, size, size_y
    data.diffuse_factor = diffuse
    if distance is not None:
        data.use_custom_distance, data.cutoff_distance = True, distance
    ob = link(scene, "TestArea", data)
    ob.location, ob.scale = location, scale
    direction = Vector(aim_at) - Vector(location)
    if direction.length > 0:
        ob.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
        ob.rotation_euler.rotate_axis("Z", roll)  # the shape turned about its normal
    return ob


def expected_light(ob) -> LocalLight:
    """The reference's light from Blender's own values (not from scene/lights.py): half-axes from the world
    matrix's columns times Size / 2 (each 1 mm to 1e6 m, and 1e-4 of the other at least), colour x Power /
    pi^2."""
    data = ob.data
    for scene in ob.users_scene:
        scene.view_layers[0].update()
    matrix = np.array(ob.matrix_world)
    square = data.shape in ("SQUARE", "DISK")
    scales = [np.linalg.norm(matrix[:3, i]) for i in (0, 1)]
    sides = [min(max(size * scale, 1e-3), 1e6) for size, scale in zip((data.size, data.size if square else data.size_y),
                                                                    scales)]
    sides = [max(side, 1e-4 * max(sides)) for side in sides]  # MIN_ASPECT
    half_x, half_y = (matrix[:3, i] / scales[i] * sides[i] / 2 for i in (0, 1))
    ellipse = data.shape in ("DISK", "ELLIPSE")
    radius = math.sqrt(area_lights.area(half_x, half_y, ellipse) / math.pi)
    return LocalLight(name=ob.name, kind="AREA", position=matrix[:3, 3], axis=-unit(matrix[:3, 2]),
                      color=np.array(data.color) * data.energy / math.pi**2, radius=max(radius, 1e-3),
                      one_minus_cos_half=3.0, blend_width=0.0,
                      range=data.cutoff_distance if data.use_custom_distance else -1.0, falloff="INVERSE_SQUARE",
                      specular_strength=0.0, specular_hardness=1.0, diffuse_factor=data.diffuse_factor,
                      half_x=half_x, half_y=half_y, ellipse=ellipse)


def floor_scene(scene, units="BLENDER"):
    """A white diffuse floor filling the view (Principled, no specular), no ambient light: in the Blender
    units the Principled path draws it, in the Original units (not saturated) the Lambert path."""
    in_blender_units(scene)
    if units == "ORIGINAL":
        scene.shaderdemo.light_units, scene.shaderdemo.saturate = "ORIGINAL", False
        scene.shaderdemo.ambient_color = (0.0, 0.0, 0.0)
    black_world(scene, "AreaBlack")
    ortho_camera(scene, FLOOR_SCALE)
    mesh = bpy.data.meshes.new("Floor")
    half = FLOOR_SCALE / 2
    mesh.from_pydata([(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(white_diffuse("FloorWhite"))
    link(scene, "Floor", mesh)
    scene.render.resolution_x = scene.render.resolution_y = FLOOR_SIZE
    scene.shaderdemo.sampling.render_samples = 1  # the reference is per pixel centre


def floor_reference(lights):
    x, y = ortho_pixel_centres(FLOOR_SIZE, FLOOR_SIZE, FLOOR_SCALE)
    positions = np.stack([x, y, np.zeros_like(x)], axis=-1)
    up = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)
    return shade_reference(up, np.ones(3), (), [0.0] * 3, False, positions, lights, up)


# --- the Principled highlight ------------------------------------------------------------------------------

def highlight_cases() -> list[dict]:
    out = []
    for shape in ("SQUARE", "DISK"):
        for metallic in (0.0, 1.0):
            for roughness in (0.1, 0.3, 0.6, 1.0):
                out.append(dict(kind="AREA", shape=shape, metallic=metallic, roughness=roughness,
                                label=f"{shape.lower()} 1 m, metallic {metallic:g}, roughness {roughness:g}"))
    return out


def set_highlight_case(scene, sphere, case: dict):
    """principled_cases' sphere with the case's material and a 1 m area light at its LIGHT_AT, aimed at the
    sphere's centre, its Specular factor 1."""
    point = dict(case, kind="POINT")
    light = principled_cases.set_case(scene, sphere, point)  # the material, the World and the light's place
    where, rotation = light.location.copy(), light.rotation_euler.copy()
    remove_light(light)
    data = bpy.data.lights.new("HighlightArea", "AREA")
    data.energy, data.shape, data.size, data.use_shadow, data.specular_factor = POWER, case["shape"], 1.0, False, 1.0
    ob = link(scene, data.name, data)
    ob.location, ob.rotation_euler = where, rotation
    return ob


# --- the shadow --------------------------------------------------------------------------------------------

def shadow_scene(scene):
    """A 10 m floor, a 1 m box (hidden from the camera) 1.5 m over its origin, a 1 m square area light 3 m up
    casting shadows; a 4 m orthographic view of the floor straight down. Returns (box, light)."""
    bmesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=5.0))
    box = bmesh_object(scene, "Box", lambda bm: bmesh.ops.create_cube(bm, size=1.0), (0.0, 0.0, SHADOW_BOX_HEIGHT))
    box.visible_camera = False
    light = add_area_light(scene, dict(_floor("SQUARE", SHADOW_LIGHT_SIZE, SHADOW_LIGHT_SIZE, SHADOW_LIGHT_HEIGHT),
                                       use_shadow=True), "ShadowArea")
    ortho_camera(scene, scale=SHADOW_SCALE, location=(0.0, 0.0, 10.0))
    scene.render.resolution_x = scene.render.resolution_y = SHADOW_SIZE
    scene.render.resolution_percentage = 100
    return box, light


def shadow_centre(image: np.ndarray) -> float:
    """The mean RGB of the shadowed floor's 2 x 2 centre pixels (under the box)."""
    half = SHADOW_SIZE // 2
    return float(image[half - 1:half + 1, half - 1:half + 1, :3].mean())


def packed_region(region: np.ndarray) -> str:
    """A (SHADOW_SIZE, SHADOW_SIZE) bool region as the hex of its packed bits (stored in the JSON)."""
    return np.packbits(region.ravel()).tobytes().hex()


def stored_region(packed: str) -> np.ndarray:
    """packed_region's inverse."""
    bits = np.unpackbits(np.frombuffer(bytes.fromhex(packed), np.uint8))[:SHADOW_SIZE * SHADOW_SIZE]
    return bits.astype(bool).reshape(SHADOW_SIZE, SHADOW_SIZE)
