"""Holdouts and Ray Visibility through F12, on a scene set up as a user does it (collections in the
Outliner, the object's Visibility panel): a Holdout collection and an object's Holdout are holes
(alpha 0, rgb 0) that hide what is behind them; Ray Visibility > Camera off and an Indirect Only
collection are not drawn but still cast their shadows (scene/visibility.py says why)."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.scenes import cube, ortho_camera, sun
from helpers.renders import render_to_exr

PLANE = np.array([0.8, 0.2, 0.2])
FRONT = np.array([0.1, 0.9, 0.1])
AMBIENT = 0.2  # the Original units' ambient floor: a shadowed point of the plane is PLANE x 0.2


@pytest.fixture(autouse=True)
def remove_collections():
    before = set(bpy.data.collections)
    yield
    bpy.data.batch_remove([c for c in bpy.data.collections if c not in before])


def in_new_collection(scene, name, ob):
    collection = bpy.data.collections.new(name)
    scene.collection.children.link(collection)
    for owner in ob.users_collection:
        owner.objects.unlink(ob)
    collection.objects.link(ob)
    return scene.view_layers[0].layer_collection.children[collection.name]


def pixel(world_x: float, world_y: float, size: int = 96, scale: float = 4.0) -> tuple[int, int]:
    """(row, column) of the pixel at a world point for ortho_camera(scale) looking down -Z."""
    return int((scale / 2 - world_y) / scale * size), int((world_x + scale / 2) / scale * size)


def build(scene):
    ortho_camera(scene, 4.0)
    sun(scene, "Overhead", (1.0, 1.0, 1.0), (0.0, 0.0, 1.0), 1.0, shadow=True)
    plane = cube(scene, "Floor", size=4.0, color=(*PLANE, 1.0))
    plane.scale.z, plane.location.z = 0.01, -0.02  # top face at z = 0
    held = cube(scene, "HeldByCollection", size=0.8)
    held.location = (-1.0, 1.0, 0.5)
    in_new_collection(scene, "Holdouts", held).holdout = True
    own = cube(scene, "OwnHoldout", size=0.8)
    own.location = (1.0, 1.0, 0.5)
    own.is_holdout = True
    front = cube(scene, "InFront", size=0.3, color=(*FRONT, 1.0))
    front.location = (-1.0, 1.0, 1.5)  # over the collection's holdout
    under = cube(scene, "UnderTheFloor", size=0.8)
    under.location = (0.0, 0.0, -1.0)
    under.is_holdout = True  # behind the floor: hidden by it, no hole
    unseen = cube(scene, "CameraOff", size=0.8)
    unseen.location = (1.0, -1.0, 1.0)
    unseen.visible_camera = False
    indirect = cube(scene, "IndirectOnly", size=0.8)
    indirect.location = (-1.0, -1.0, 1.0)
    in_new_collection(scene, "Indirect", indirect).indirect_only = True


def test_holdouts_are_holes_and_hidden_objects_cast_shadows(addon, scene, tmp_path):
    build(scene)
    image = render_to_exr(scene, tmp_path / "holdouts.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert sorted(stats["holdouts"]) == ["HeldByCollection", "OwnHoldout", "UnderTheFloor"]
    assert sorted(stats["hidden_from_camera"]) == ["CameraOff", "IndirectOnly"]
    assert stats["passes"].index("holdouts") < stats["passes"].index("lit_objects")  # the holes first
    for x, y in ((-0.75, 0.75), (1.0, 1.0)):  # both holdouts (off the front cube): alpha 0, rgb 0
        assert np.array_equal(image[pixel(x, y)], [0.0, 0.0, 0.0, 0.0]), (x, y, image[pixel(x, y)])
    assert np.abs(image[pixel(-1.0, 1.0)] - [*FRONT, 1.0]).max() <= 1e-3  # in front of a hole: drawn
    assert np.abs(image[pixel(0.0, 0.0)] - [*PLANE, 1.0]).max() <= 1e-3  # behind the floor: no hole
    assert np.abs(image[pixel(0.0, 1.6)] - [*PLANE, 1.0]).max() <= 1e-3  # the lit floor
    for x, y in ((1.0, -1.0), (-1.0, -1.0)):  # not drawn: the floor, in their shadow
        assert np.abs(image[pixel(x, y)] - [*(PLANE * AMBIENT), 1.0]).max() <= 0.02, (x, y, image[pixel(x, y)])


def test_the_last_frame_panel_counts_holdouts_and_hidden_objects(addon, scene, tmp_path):
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    build(scene)
    render_to_exr(scene, tmp_path / "panel.exr", as_active=True)
    labels = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats)
    assert any(label.startswith("2 objects, 3 holdouts, 2 hidden from the camera; lights drawn: 1 of 1 suns")
               for label in labels), labels


def test_shadow_ray_visibility_off_casts_no_shadow(addon, scene, tmp_path):
    build(scene)
    bpy.data.objects["CameraOff"].visible_shadow = False
    image = render_to_exr(scene, tmp_path / "no_shadow.exr", as_active=True)
    assert np.abs(image[pixel(1.0, -1.0)] - [*PLANE, 1.0]).max() <= 1e-3
