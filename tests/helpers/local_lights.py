"""Spot and point lights as a user adds them, and the float64 reference's light made from Blender's
own values (tests/effects/test_local_lights.py, test_light_lists.py)."""

from __future__ import annotations

import math

import bpy
import numpy as np
from mathutils import Vector
from helpers.scenes import link, unit

from shaderdemo_addon.scene.lights import LocalLight


def local_light(scene, kind="SPOT", location=(0.5, 0.3, 3.0), aim_at=(0.2, 0.0, 0.0), power=200.0,
                size_degrees=60.0, blend=0.3, distance=None, falloff="ORIGINAL", specular=0.0, color=(1, 0.9, 0.8)):
    data = bpy.data.lights.new(f"Test{kind}", kind)
    data.use_shadow = False
    data.energy = power
    data.color = color
    if kind == "SPOT":
        data.spot_size = math.radians(size_degrees)
        data.spot_blend = blend
    if distance is not None:
        data.use_custom_distance = True
        data.cutoff_distance = distance
    data.shaderdemo.local_lights.falloff = falloff
    data.shaderdemo.local_lights.use_specular = specular > 0
    data.shaderdemo.local_lights.specular_strength = specular
    data.shaderdemo.local_lights.specular_hardness = 20.0
    ob = link(scene, f"Test{kind}", data)
    ob.location = location
    direction = Vector(aim_at) - Vector(location)
    if direction.length > 0:
        ob.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    return ob


def expected_light(ob) -> LocalLight:
    """The reference's light, derived here from Blender's own values (not from snapshot.py)."""
    data = ob.data
    bpy.context.view_layer.update()
    matrix = np.array(ob.matrix_world)
    spot = data.type == "SPOT"
    half = data.spot_size / 2 if spot else math.pi
    return LocalLight(
        name=ob.name, kind=data.type, position=matrix[:3, 3], axis=-unit(matrix[:3, 2]),
        color=np.array(data.color) * data.energy / (4 * math.pi**2), radius=max(data.shadow_soft_size, 1e-3),
        one_minus_cos_half=(1 - math.cos(half)) if spot else 3.0,
        blend_width=(1 - math.cos(half)) * data.spot_blend if spot else 0.0,
        range=data.cutoff_distance if data.use_custom_distance else -1.0, falloff=data.shaderdemo.local_lights.falloff,
        specular_strength=data.shaderdemo.local_lights.specular_strength if data.shaderdemo.local_lights.use_specular else 0.0,
        specular_hardness=data.shaderdemo.local_lights.specular_hardness)
