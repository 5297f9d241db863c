"""Small builders of real Blender objects for the tests."""

from __future__ import annotations

import bmesh
import bpy

from shaderdemo_addon.blender import demos
from shaderdemo_addon.blender.demos import add_mesh, add_sun
import numpy as np
from mathutils import Euler

BACKGROUND = np.array([0.1, 0.2, 0.3, 1.0])


def link(scene, name, data):
    ob = bpy.data.objects.new(name, data)
    scene.collection.objects.link(ob)
    return ob


def ortho_camera(scene, scale=2.4, location=(0.0, 0.0, 10.0), rotation=(0.0, 0.0, 0.0)):
    """Orthographic camera; at rotation 0 it looks down world -Z with +Y up."""
    data = bpy.data.cameras.new("TestCamera")
    data.type = "ORTHO"
    data.ortho_scale = scale
    camera = link(scene, "TestCamera", data)
    camera.location = location
    camera.rotation_euler = rotation
    scene.camera = camera
    return camera


def material(name, color):
    """A material of `color` (its Principled Base Color where it has nodes, and its Viewport Display)."""
    return demos.new_material(name, color)


def mesh_object(scene, name, build, color=(0.8, 0.8, 0.8, 1.0), smooth=True):
    """The add-on's own demo builder, smooth-shaded unless asked otherwise."""
    return add_mesh(scene, name, build, color, smooth)


def sphere(scene, name="Sphere", radius=1.0, segments=128, rings=64, **kwargs):
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_uvsphere(
        bm, u_segments=segments, v_segments=rings, radius=radius, calc_uvs=True), **kwargs)


def cube(scene, name="Cube", size=1.0, **kwargs):
    kwargs.setdefault("smooth", False)
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_cube(bm, size=size, calc_uvs=True), **kwargs)


def sun(scene, name, color, direction_to_light, strength=1.0, shadow=False):
    """A sun; shadows off unless asked (Blender's default is on), so tests run only what they test."""
    return add_sun(scene, name, color, direction_to_light, strength, shadow)


def unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def ortho_pixel_centres(width, height, scale):
    """World x, y of each pixel centre for ortho_camera() at rotation 0 (row 0 at the top)."""
    aspect = width / height
    half_w = scale / 2 if aspect >= 1 else scale / 2 * aspect
    half_h = half_w / aspect
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * half_w
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * half_h
    return np.meshgrid(xs, ys)


def floor(scene, half=3.0, name="Floor"):
    """A white flat-shaded square of 2 * half on the XY plane (one quad)."""
    return mesh_object(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=half),
                       color=(1.0, 1.0, 1.0, 1.0), smooth=False)


INTEROCULAR = 0.4  # stereo_scene's distance between the eyes


def perspective_camera(scene, name="StereoCamera", location=(0.0, -6.0, 0.0)):
    """A perspective camera looking along +Y (stereo_scene's)."""
    data = bpy.data.cameras.new(name)
    camera = link(scene, name, data)
    camera.location, camera.rotation_euler = location, (np.pi / 2, 0.0, 0.0)  # looking along +Y
    return camera


def stereo_scene(scene, mode: str):
    """A stereo camera (convergence `mode`, INTEROCULAR apart, converging 6 m ahead) writing individual
    views, a sphere at the convergence distance and a cube nearer; returns the camera."""
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    camera = perspective_camera(scene)
    scene.camera = camera
    camera.data.stereo.convergence_mode = mode
    camera.data.stereo.interocular_distance = INTEROCULAR
    camera.data.stereo.convergence_distance = 6.0
    camera.data.stereo.pivot = "CENTER"  # the eyes either side of the camera (Blender's default: LEFT)
    scene.render.use_multiview = True
    scene.render.views_format = "STEREO_3D"
    scene.render.image_settings.views_format = "INDIVIDUAL"
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, -1.0, 0.5))
    far = sphere(scene, "AtConvergence", radius=0.4, segments=24, rings=12, color=(0.9, 0.3, 0.2, 1.0))
    far.location = (0.0, 0.0, 0.0)  # 6 m in front: the convergence distance
    near = cube(scene, "Near", size=0.5, color=(0.2, 0.8, 0.3, 1.0))
    near.location = (-0.6, -3.0, 0.0)  # clear of the sphere in both views
    return camera


__all__ = ["BACKGROUND", "Euler", "INTEROCULAR", "cube", "floor", "link", "material", "mesh_object", "ortho_camera",
           "ortho_pixel_centres", "perspective_camera", "sphere", "stereo_scene", "sun", "unit"]
