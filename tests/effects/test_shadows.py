"""Shadow maps against ray-cast truth, bias against acne, only-when-needed, extremes."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector
from mathutils.bvhtree import BVHTree
from helpers.scenes import cube, floor, ortho_camera, ortho_pixel_centres, sun, unit

SIZE = 128
SCALE = 6.0


def floor_and_cube(scene, direction=(0.6, 0.3, 1.0)):
    ortho_camera(scene, SCALE)
    floor(scene)
    box = cube(scene, size=1.0)
    box.location = (0.0, 0.0, 0.5)  # resting on the floor
    key = sun(scene, "Key", (1, 1, 1), direction, 0.8, shadow=True)
    return box, key


def floor_of(scene):
    return next(ob for ob in scene.objects if ob.name.startswith("Floor"))


def render_pair(addon, scene, light):
    shadowed = addon.render_image(scene, SIZE, SIZE)
    stats = addon.last_frame_stats()
    light.data.use_shadow = False
    plain = addon.render_image(scene, SIZE, SIZE)
    light.data.use_shadow = True
    return shadowed, plain, stats


def ray_cast_mask(box, light):
    """Truth: for each pixel on the floor, does a ray towards the sun hit the cube? (BVH ray casts)"""
    bpy.context.view_layer.update()
    mesh = box.data
    world = box.matrix_world
    tree = BVHTree.FromPolygons([world @ v.co for v in mesh.vertices], [p.vertices[:] for p in mesh.polygons])
    to_light = Vector(unit(np.array(light.matrix_world.to_3x3().col[2])))
    xs, ys = ortho_pixel_centres(SIZE, SIZE, SCALE)
    shadow = np.zeros((SIZE, SIZE), bool)
    on_floor = np.zeros((SIZE, SIZE), bool)
    down = Vector((0.0, 0.0, -1.0))
    for row in range(SIZE):
        for col in range(SIZE):
            x, y = float(xs[row, col]), float(ys[row, col])
            if tree.ray_cast(Vector((x, y, 10.0)), down)[0] is not None:
                continue  # the camera sees the cube here
            on_floor[row, col] = True
            shadow[row, col] = tree.ray_cast(Vector((x, y, 1e-4)), to_light)[0] is not None
    return shadow, on_floor


def test_shadow_mask_matches_ray_cast_truth(addon, scene):
    """IoU of shadowed floor pixels (shadowed render darker than the unshadowed one by > 0.05)
    against BVH ray casts towards the sun, at 2048^2 and PCF 3x3 (the defaults)."""
    box, key = floor_and_cube(scene)
    assert scene.shaderdemo.shadows.resolution == "2048" and scene.shaderdemo.shadows.filter == "PCF3"
    shadowed, plain, stats = render_pair(addon, scene, key)
    assert stats["passes"] == ["shadow_depth:Key", "lit_objects"]
    truth, on_floor = ray_cast_mask(box, key)
    measured = (plain[..., 0] - shadowed[..., 0] > 0.05) & on_floor
    iou = (measured & truth).sum() / (measured | truth).sum()
    assert truth.sum() > 200 and iou >= 0.9, iou
    # in the shadow only the ambient remains: 0.2 on the white floor
    assert np.allclose(shadowed[..., 0][truth & measured], 0.2, atol=0.02)


@pytest.mark.parametrize("zenith_degrees", [0.0, 45.0, 75.0, 85.0])
def test_no_acne_on_a_lit_floor(addon, scene, zenith_degrees):
    ortho_camera(scene, SCALE)
    floor(scene)
    angle = math.radians(zenith_degrees)
    key = sun(scene, "Key", (1, 1, 1), (math.sin(angle), 0.0, math.cos(angle)), 0.8, shadow=True)
    shadowed, plain, stats = render_pair(addon, scene, key)
    assert stats["passes"][0] == "shadow_depth:Key"  # the floor casts (onto itself) and receives
    assert np.abs(shadowed - plain).max() < 1e-4, "self-shadowing acne on a flat floor"


def test_only_when_needed(addon, scene):
    box, key = floor_and_cube(scene)
    key.data.use_shadow = False
    addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert not [p for p in stats["passes"] if p.startswith("shadow")]
    assert not [t for t in stats["textures"] if t["name"].startswith("shadow")]
    key.data.use_shadow = True
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.shaderdemo.shadows.receive = False
    addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["shadow_maps"] == []
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.shaderdemo.shadows.receive = True
    addon.render_image(scene, 32, 32)
    assert addon.last_frame_stats()["passes"] == ["shadow_depth:Key", "lit_objects"]
    addon.render_image(scene, 32, 32)  # nothing changed: the map is re-used
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["shadow_maps"][0]["rendered"] is False
    box.location.x += 0.3  # a caster moved: render the map again
    addon.render_image(scene, 32, 32)
    assert addon.last_frame_stats()["passes"] == ["shadow_depth:Key", "lit_objects"]


def test_casters_outside_the_view_cast_into_it(addon, scene):
    ortho_camera(scene, 2.0)  # sees x, y in [-1, 1]
    floor(scene, half=6.0)
    tower = cube(scene, size=1.0)
    tower.location = (2.5, 0.0, 0.5)
    tower.scale.z = 3.0
    key = sun(scene, "Low", (1, 1, 1), (1.0, 0.0, 0.5), 0.8, shadow=True)
    shadowed, plain, _ = render_pair(addon, scene, key)
    assert (plain[..., 0] - shadowed[..., 0] > 0.05).mean() > 0.2


def test_points_outside_a_spot_frustum_are_lit(addon, scene):
    ortho_camera(scene, 12.0)
    floor(scene, half=6.0)
    blocker = cube(scene, size=0.1)
    blocker.location = (1.0, 0.0, 0.05)
    data = bpy.data.lights.new("Wide", "SPOT")
    data.spot_size, data.spot_blend, data.energy, data.use_shadow = math.pi, 0.0, 400.0, True
    spot = bpy.data.objects.new("Wide", data)
    scene.collection.objects.link(spot)
    spot.location = (0.0, 0.0, 0.25)  # aims down -Z
    shadowed, plain, stats = render_pair(addon, scene, spot)
    assert stats["passes"][0] == "shadow_depth:Wide"
    xs, ys = ortho_pixel_centres(SIZE, SIZE, 12.0)
    off_axis = np.degrees(np.arctan2(np.hypot(xs, ys), 0.25))
    outside = (off_axis > 86.0) & (off_axis < 89.5)  # beyond the 170-degree shadow frustum, inside the cone
    assert outside.sum() > 100
    assert np.abs(shadowed[outside] - plain[outside]).max() < 1e-6
    assert (plain[..., 0] - shadowed[..., 0] > 0.05).any()  # the blocker still shadows near the axis


def test_extreme_near_and_far_stay_finite(addon, scene):
    camera = ortho_camera(scene, 20000.0, location=(0.0, 0.0, 20000.0))
    camera.data.clip_end = 40000.0  # the floor in view (a sun's cascades are fitted to what the camera sees)
    floor(scene, half=10000.0)
    grain = cube(scene, size=0.001)
    grain.location = (0.0, 0.0, 0.0005)
    sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0), 0.8, shadow=True)
    data = bpy.data.lights.new("Spot", "SPOT")
    data.use_shadow = True
    spot = bpy.data.objects.new("Spot", data)
    scene.collection.objects.link(spot)
    spot.location = (0.0, 0.0, 0.01)
    image = addon.render_image(scene, 32, 32)
    assert np.isfinite(image).all() and len(addon.last_frame_stats()["shadow_maps"]) == 2
    assert np.abs(image[..., :3] - (0.1, 0.2, 0.3)).max() > 0.1  # the lit floor, not the background
    camera.data.clip_end = 100.0  # the camera sees no receiver: the sun needs no map
    addon.render_image(scene, 32, 32)
    assert [m["light"] for m in addon.last_frame_stats()["shadow_maps"]] == [spot.name]


def test_shadows_compose_with_cel_and_wave(addon, scene):
    box, key = floor_and_cube(scene)
    floor_ob = floor_of(scene)
    floor_ob.shaderdemo.shading_model = "CEL"
    shadowed, _, _ = render_pair(addon, scene, key)
    truth, on_floor = ray_cast_mask(box, key)
    core = truth & np.roll(truth, 2, 0) & np.roll(truth, -2, 0) & np.roll(truth, 2, 1) & np.roll(truth, -2, 1)
    assert np.allclose(shadowed[..., 0][core], 0.2, atol=1e-4)  # shadowed texels: the lowest cel band
    box.shaderdemo.wave.enabled, box.shaderdemo.wave.height, box.shaderdemo.wave.length = True, 0.3, 1.0
    scene.frame_set(1)
    a = addon.render_image(scene, SIZE, SIZE)
    scene.frame_set(12)
    b = addon.render_image(scene, SIZE, SIZE)
    assert "shadow_depth:Key" in addon.last_frame_stats()["passes"]  # the waving caster re-renders its map
    assert np.abs(a - b)[on_floor].max() > 0.1  # and its shadow moves
    scene.frame_set(1)


def test_each_filter_is_compiled_in_and_matches_its_mask(addon, scene):
    """The filter is compile-time (only its fetches are in the shader): each one compiles its own
    surface variant, keeps the shadow where the ray casts put it, and softer filters leave more
    partly lit pixels at the edge than NONE."""
    box, key = floor_and_cube(scene)
    partial, truth = {}, None
    for name, code in (("NONE", 0), ("PCF3", 1), ("PCF5", 2), ("POISSON", 3)):
        scene.shaderdemo.shadows.filter = name
        shadowed, plain, stats = render_pair(addon, scene, key)
        if truth is None:  # after the first render has evaluated the cube's transform
            truth, on_floor = ray_cast_mask(box, key)
        assert f"lit[suns=1,local=0,shadows=1,filter={code}]" in addon.render.renderer.get_renderer().shaders.compiled_names
        ratio = shadowed[..., 0][on_floor] / plain[..., 0][on_floor]
        measured = (plain[..., 0] - shadowed[..., 0] > 0.05) & on_floor
        iou = (measured & truth).sum() / (measured | truth).sum()
        assert iou >= 0.85, (name, iou)
        partial[name] = np.count_nonzero((ratio > 0.3) & (ratio < 0.95))
    assert partial["PCF5"] > partial["NONE"] and partial["POISSON"] > partial["NONE"]
