"""A stereo scene for multiview renders: a perspective camera with stereo settings, writing each view
as its own file, and two objects at known depths."""

from __future__ import annotations

import bpy
import numpy as np

from .scenes import cube, link, sphere, sun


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

