"""The area-light cases: one area light over light_unit_cases' white plane (its value at the origin, a 1 cm
orthographic view), a Principled sphere under an area light (principled_cases' means: the inner disc and
the quadrant facing the light), and a box between an area light and the floor (the value in its shadow and
a 64 px view of the floor around it). Shared by benchmarks/eevee_area_lights.py (EEVEE's numbers, once,
into tests/data/eevee_area_lights.json) and tests/scene/test_area_lights.py (ours against them)."""

from __future__ import annotations

import math

import bmesh
import bpy
from mathutils import Vector

from . import principled_cases
from .scenes import bmesh_object, link, ortho_camera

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
    data = light.data
    bpy.data.objects.remove(light)
    bpy.data.lights.remove(data)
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
