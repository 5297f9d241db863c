"""Point-light shadows: Blender's startup scene with a floor under the cube (its 1000 W point light casts
shadows) through F12 has EEVEE's shadow region (intersection over union >= 0.95 of the region EEVEE's
render gives, benchmarks/eevee_point_shadows.py, held in tests/data/eevee_point_shadow_region.npz); a
box between a point light and the floor darkens the floor as EEVEE's does; each of the six faces of the
map shadows its own side; the map is drawn only where a point light casts."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers import point_shadow_cases as cases
from helpers import principled_cases
from helpers.paths import DATA
from helpers.renders import render_to_exr
from mathutils import Vector

from shaderdemo_addon.effects.lit.principled_reference import principled_reference
from shaderdemo_addon.effects.shadows.point_faces import face_of
from shaderdemo_addon.scene.principled import DEFAULT_SURFACE

# EEVEE's numbers of the box case (benchmarks/eevee_point_shadows.py, bpy 5.0.1): the floor under the box
EEVEE_UNDER_BOX = 0.0
LIT_AT_3M = 1000.0 / (4 * math.pi**2 * 9.0) * 0.8  # the default material's 0.8 grey's diffuse, no box: 2.25


@pytest.fixture
def startup_with_floor(addon):
    """Blender's startup scene (loaded by `import bpy`; given back as it was) with a 20 m floor at z = -1."""
    scene = bpy.data.scenes["Scene"]
    kept = (scene.render.engine, scene.render.resolution_x, scene.render.resolution_y, scene.render.filepath)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y = cases.SIZE
    floor = cases.add_floor(scene)
    try:
        yield scene
    finally:
        bpy.data.objects.remove(floor)
        scene.render.engine, scene.render.resolution_x, scene.render.resolution_y, scene.render.filepath = kept


def test_the_startup_scene_has_eevees_point_light_shadow(addon, startup_with_floor, tmp_path):
    scene = startup_with_floor
    count = iter(range(100))
    with_shadow, without_shadow = cases.render_both(
        scene, scene.objects["Cube"], lambda s: render_to_exr(s, tmp_path / f"f12_{next(count)}.exr", as_active=True))
    ours = cases.shadow_region(with_shadow, without_shadow)
    eevee = np.load(DATA / "eevee_point_shadow_region.npz")["region"]
    iou = (ours & eevee).sum() / (ours | eevee).sum()
    assert eevee.sum() > 0.05 * eevee.size  # a region worth comparing (EEVEE: ~9 % of the lower half)
    assert iou >= 0.95, iou
    stats = addon.last_frame_stats()
    # its Radius (0.1) softens EEVEE's shadow edge and ours (effects/shadows/softness.py), without a warning
    assert [(m["light"], m["soft"], m["light_size"]) for m in stats["shadow_maps"]] == [("Light", True, pytest.approx(0.1))]
    assert stats["warnings"] == []


def test_a_box_shadows_the_floor_under_it_as_in_eevee(addon, scene, tmp_path):
    scene.shaderdemo.light_units = "BLENDER"  # EEVEE's units, as a scene a user makes has them
    box = cases.box_scene(scene)
    shadowed = render_to_exr(scene, tmp_path / "box.exr")[..., :3].mean()
    assert shadowed == pytest.approx(EEVEE_UNDER_BOX, abs=1e-3)
    box.visible_shadow = False
    # the floor has no material: EEVEE's default surface, a default Principled (its diffuse less what its
    # specular reflects, plus the point light's GGX highlight straight back at the camera)
    snapshot = principled_cases.snapshot_of(scene, 8, 8)
    up = np.array([[0.0, 0.0, 1.0]])
    lit = principled_reference(up, np.zeros((1, 3)), up, (0.8, 0.8, 0.8), DEFAULT_SURFACE, (), snapshot.local_lights)
    assert lit.mean() > LIT_AT_3M  # the highlight is more than the diffuse loses
    assert render_to_exr(scene, tmp_path / "no_box.exr")[..., :3].mean() == pytest.approx(lit.mean(), rel=2e-3)
    [shadow] = addon.last_frame_stats()["shadow_maps"]
    assert shadow["size"] == [3 * shadow["resolution"], 2 * shadow["resolution"]]  # six faces, 3 x 2


@pytest.mark.parametrize("face", range(6))
def test_each_face_shadows_its_own_side(addon, scene, face, tmp_path):
    """A blocker on each side of a point light in the middle of a box room: the wall behind it is dark there,
    lit elsewhere, and the face the lookup picks for that wall is the one its side's axis says."""
    scene.shaderdemo.light_units = "BLENDER"
    axis, sign = face // 2, -1.0 if face % 2 else 1.0
    direction = np.zeros(3)
    direction[axis] = sign
    assert face_of(direction * 3.0 + 0.4)[0] == face
    light = bpy.data.objects.new("Point", bpy.data.lights.new("Point", "POINT"))
    light.data.energy, light.data.use_shadow = 5000.0, True
    scene.collection.objects.link(light)
    wall = cases.add_floor(scene, 6.0, 0.0)  # a wall 3 m from the light, facing it
    wall.rotation_euler = {0: (0.0, math.pi / 2, 0.0), 1: (math.pi / 2, 0.0, 0.0), 2: (0.0, 0.0, 0.0)}[axis]
    wall.location = direction * 3.0
    blocker = cases.add_floor(scene, 0.6, 0.0)
    blocker.rotation_euler, blocker.location = wall.rotation_euler, direction * 1.5
    blocker.visible_camera = False
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.type, camera.data.ortho_scale = "ORTHO", 4.0
    camera.location = direction * 2.5  # inside the room, between the light and the wall, looking at it
    camera.rotation_euler = Vector(direction).to_track_quat("-Z", "Y" if axis != 1 else "Z").to_euler()
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = 32
    image = render_to_exr(scene, tmp_path / "wall.exr")[..., :3].mean(axis=-1)
    centre, corner = image[14:18, 14:18].mean(), image[1:4, 1:4].mean()
    assert centre < 0.02 * corner and corner > 0.1, (centre, corner)  # the blocker's shadow, the lit wall around
