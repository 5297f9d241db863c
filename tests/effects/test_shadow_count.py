"""Up to MAX_SHADOWS (8) lights cast shadows in one frame, each through its own sampler slot; a ninth is
named in a warning. Eight spots in a row, each over a box (hidden from the camera) over the floor: the
floor under every box is in its spot's shadow."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
from helpers.renders import render_to_exr
from helpers.scenes import bmesh_object, in_blender_units, ortho_camera

from shaderdemo_addon.draw.frame_data import MAX_SHADOWS

SPACING = 1.0


def _row(scene, count):
    bmesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=10.0))
    for i in range(count):
        x = (i - (count - 1) / 2) * SPACING
        box = bmesh_object(scene, f"Box{i}", lambda bm: bmesh.ops.create_cube(bm, size=0.2), (x, 0.0, 1.0))
        box.visible_camera = False
        light = bpy.data.lights.new(f"Spot{i}", "SPOT")
        light.energy, light.use_shadow, light.spot_size, light.shadow_soft_size = 300.0, True, math.radians(40), 0.0
        ob = bpy.data.objects.new(f"Spot{i}", light)
        ob.location = (x, 0.0, 2.0)
        scene.collection.objects.link(ob)


def test_eight_lights_cast_shadows_and_a_ninth_is_named(addon, scene, tmp_path):
    assert MAX_SHADOWS == 8
    in_blender_units(scene)
    _row(scene, MAX_SHADOWS)
    ortho_camera(scene, scale=MAX_SHADOWS * SPACING)
    scene.render.resolution_x, scene.render.resolution_y = 16 * MAX_SHADOWS, 16
    image = render_to_exr(scene, tmp_path / "eight.exr")[..., :3].mean(axis=-1)
    stats = addon.last_frame_stats()
    assert [m["light"] for m in stats["shadow_maps"]] == [f"Spot{i}" for i in range(MAX_SHADOWS)]
    assert stats["warnings"] == [] and np.isfinite(image).all()
    row = image[8]
    for i in range(MAX_SHADOWS):
        under, beside = row[16 * i + 8], row[16 * i + 2]  # under box i, and 0.375 m to its side
        assert under < 0.2 * beside, (i, under, beside)
    extra = bpy.data.lights.new("Spot8", "SPOT")
    extra.use_shadow = True
    scene.collection.objects.link(bpy.data.objects.new("Spot8", extra))
    render_to_exr(scene, tmp_path / "nine.exr")
    stats = addon.last_frame_stats()
    assert len(stats["shadow_maps"]) == MAX_SHADOWS
    assert f"{MAX_SHADOWS + 1} lights cast shadows: only the first {MAX_SHADOWS} do" in stats["warnings"]
