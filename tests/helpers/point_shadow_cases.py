"""The point-light shadow cases: Blender's startup scene (its 1000 W point light casts shadows) with a
20 m floor under the cube, and a 1000 W point light 3 m over a floor with a box between them. Shared by
benchmarks/eevee_point_shadows.py (EEVEE's shadow region and values, rendered once) and
tests/effects/test_point_shadows.py (ours, against them).

The shadow region is found as EEVEE's and ours alike: the frame rendered with the cube hidden from the
camera (so the floor under it shows), once casting its shadow and once not (Object > Visibility > Ray
Visibility > Shadow off); where the floor keeps less than half its light, it is in the shadow."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from .scenes import bmesh_object

SIZE = (160, 90)  # the startup camera's 16:9
FLOOR_SIZE, FLOOR_Z = 20.0, -1.0
BOX_LIGHT_HEIGHT, BOX_HEIGHT = 3.0, 1.5


def add_floor(scene, size: float = FLOOR_SIZE, z: float = FLOOR_Z):
    """A square plane of `size` at height z, as Add > Mesh > Plane makes it (the default material grey)."""
    return bmesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=size / 2),
                        (0.0, 0.0, z))


def shadow_region(with_shadow: np.ndarray, without_shadow: np.ndarray) -> np.ndarray:
    """Pixels of the floor that keep less than half of their light (mean RGB) where the cube casts."""
    lit = without_shadow[..., :3].mean(axis=-1)
    shadowed = with_shadow[..., :3].mean(axis=-1)
    return (lit > 0.02) & (shadowed < 0.5 * lit)


def render_both(scene, cube, render) -> tuple[np.ndarray, np.ndarray]:
    """render(scene) -> (H, W, 4) with the cube hidden from the camera, casting its shadow and not."""
    kept = (cube.visible_camera, cube.visible_shadow)
    cube.visible_camera = False
    try:
        with_shadow = render(scene)
        cube.visible_shadow = False
        without_shadow = render(scene)
    finally:
        cube.visible_camera, cube.visible_shadow = kept
    return with_shadow, without_shadow


def box_scene(scene):
    """A 1000 W point light 3 m over the origin of a floor, a 1 m box (hidden from the camera) half-way,
    seen by a 1 cm orthographic camera straight above the origin (every pixel sees the origin)."""
    add_floor(scene, 10.0, 0.0)
    box = bmesh_object(scene, "Box", lambda bm: bmesh.ops.create_cube(bm, size=1.0), (0.0, 0.0, BOX_HEIGHT))
    box.visible_camera = False
    light = bpy.data.objects.new("Point", bpy.data.lights.new("Point", "POINT"))
    light.data.energy, light.data.use_shadow = 1000.0, True
    light.location.z = BOX_LIGHT_HEIGHT
    scene.collection.objects.link(light)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.type, camera.data.ortho_scale = "ORTHO", 0.01
    camera.location.z = 10.0
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = 8
    return box
