"""The light-unit cases: one light over a white diffuse plane, the value at the plane's origin.

Shared by benchmarks/eevee_light_units.py (which renders them with EEVEE once and prints the
numbers) and tests/scene/test_light_units.py (which holds those numbers and renders the same scenes
with our engine). The camera is orthographic, 1 cm across, straight above the origin, so every
pixel of the tiny image sees the same point of the plane, even where a spot's edge is steep.
"""

from __future__ import annotations

import math

import bmesh
import bpy
from mathutils import Vector

from .scenes import black_world, bmesh_object

SIZE = 8  # pixels a side: every pixel sees the origin to within 0.6 mm
SPOT_SIZE_DEGREES, SPOT_BLEND = 60.0, 0.3


def _inner_edge_degrees(size_degrees: float, blend: float, t: float) -> float:
    """The off-axis angle where Blender's spot mask smoothstep((cos a - cos h) / ((1 - cos h) blend)) has
    argument t: 1 is where the blend begins (full light inside), 0 the cone's rim."""
    cos_half = math.cos(math.radians(size_degrees / 2))
    return math.degrees(math.acos(cos_half + t * (1.0 - cos_half) * blend))


def cases() -> list[dict]:
    """Every case: kind, energy (W or strength), distance (m), incidence (degrees from the normal),
    off_axis (degrees from the spot's axis), and a short label."""
    out = []
    for strength in (1.0, 3.0, 5.0):
        for incidence in (0.0, 30.0, 60.0):
            out.append(dict(kind="SUN", energy=strength, distance=0.0, incidence=incidence, off_axis=0.0))
    for kind in ("POINT", "SPOT"):
        for power in (100.0, 1000.0, 2500.0):
            for distance in (2.0, 5.0, 10.0):
                for incidence in (0.0, 30.0, 60.0):
                    out.append(dict(kind=kind, energy=power, distance=distance, incidence=incidence, off_axis=0.0))
    for where, off_axis in (("centre", 0.0), ("half-way", SPOT_SIZE_DEGREES / 4),
                            ("blend edge", _inner_edge_degrees(SPOT_SIZE_DEGREES, SPOT_BLEND, 1.0)),
                            ("mid-blend", _inner_edge_degrees(SPOT_SIZE_DEGREES, SPOT_BLEND, 0.5)),
                            ("outer blend", _inner_edge_degrees(SPOT_SIZE_DEGREES, SPOT_BLEND, 0.25))):
        out.append(dict(kind="SPOT", energy=1000.0, distance=5.0, incidence=0.0, off_axis=round(off_axis, 4),
                        cone=where))
    for case in out:
        case["label"] = (f"{case['kind'].lower()} {case['energy']:g}{'' if case['kind'] == 'SUN' else ' W'}"
                         + (f" at {case['distance']:g} m" if case["kind"] != "SUN" else "")
                         + f", {case['incidence']:g} deg" + (f", cone {case['cone']}" if "cone" in case else ""))
    return out


def white_diffuse(name: str):
    """A white diffuse material as EEVEE and Cycles see it: Principled, roughness 1, no specular."""
    material = bpy.data.materials.new(name)
    material.diffuse_color = (1.0, 1.0, 1.0, 1.0)
    if material.node_tree is None:
        material.use_nodes = True
    principled = material.node_tree.nodes["Principled BSDF"]
    principled.inputs["Base Color"].default_value = (1.0, 1.0, 1.0, 1.0)
    principled.inputs["Roughness"].default_value = 1.0
    principled.inputs["Specular IOR Level"].default_value = 0.0
    return material


def plane_scene(scene) -> None:
    """A 60 m white plane (Principled: roughness 1, no specular) at z = 0, the tiny camera, a black World."""
    plane = bmesh_object(scene, "UnitsPlane", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1,
                                                                                   size=30.0))
    plane.data.materials.append(white_diffuse("UnitsWhite"))
    camera_data = bpy.data.cameras.new("UnitsCamera")
    camera_data.type, camera_data.ortho_scale = "ORTHO", 0.01
    camera_data.clip_start, camera_data.clip_end = 0.01, 10.0
    camera = bpy.data.objects.new("UnitsCamera", camera_data)
    camera.location = (0.0, 0.0, 1.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    black_world(scene, "UnitsBlack")


def add_light(scene, case: dict):
    """The case's light: a sun from `incidence`, or a spot/point at `distance` from the origin in that
    direction, a spot aimed `off_axis` degrees away from the origin (about the Y axis)."""
    kind = case["kind"]
    light = bpy.data.lights.new(f"Units{kind.title()}", kind)
    light.energy = case["energy"]
    light.use_shadow = False
    light.specular_factor = 0.0
    if kind == "SPOT":
        light.spot_size, light.spot_blend = math.radians(SPOT_SIZE_DEGREES), SPOT_BLEND
    ob = bpy.data.objects.new(light.name, light)
    scene.collection.objects.link(ob)
    incidence = math.radians(case["incidence"])
    towards_light = Vector((math.sin(incidence), 0.0, math.cos(incidence)))
    if kind == "SUN":
        ob.rotation_euler = towards_light.to_track_quat("Z", "Y").to_euler()  # shines along its -Z
        return ob
    ob.location = towards_light * case["distance"]
    off_axis = math.radians(case["off_axis"])
    aim = -towards_light
    aim = Vector((aim.x * math.cos(off_axis) + aim.z * math.sin(off_axis), 0.0,
                  -aim.x * math.sin(off_axis) + aim.z * math.cos(off_axis)))
    ob.rotation_euler = aim.to_track_quat("-Z", "Y").to_euler()
    return ob


def analytic(case: dict) -> float:
    """What Blender's units say: sun strength / pi x cos, point power / (4 pi^2 d^2) x cos, x the spot mask."""
    cos_incidence = math.cos(math.radians(case["incidence"]))
    if case["kind"] == "SUN":
        return case["energy"] / math.pi * cos_incidence
    value = case["energy"] / (4 * math.pi**2 * case["distance"] ** 2) * cos_incidence
    if case["kind"] == "SPOT":
        cos_half = math.cos(math.radians(SPOT_SIZE_DEGREES / 2))
        t = (math.cos(math.radians(case["off_axis"])) - cos_half) / ((1 - cos_half) * SPOT_BLEND)
        t = min(max(t, 0.0), 1.0)
        value *= t * t * (3 - 2 * t)
    return value
