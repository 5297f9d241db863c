"""The World-light cases EEVEE is measured on (benchmarks/eevee_world_light.py) and the tests compare
with (tests/effects/test_world_light.py): a white diffuse sphere (Principled: roughness 1, no
specular) seen side-on by an orthographic camera, lit only by its World: one of Blender's studio HDRIs
(as an Environment Texture, plain and through a Mapping rotation) or the default Sky Texture."""

from __future__ import annotations

import math
import os

import bmesh
import bpy
import numpy as np

from .light_unit_cases import white_diffuse
from .scenes import bmesh_object, new_world

SIZE = 64  # pixels of the square render
SCALE = 2.2  # the orthographic view's width (the sphere's radius is 1)
HDRI = "forest.exr"  # in every bpy wheel: bpy.utils.system_resource('DATAFILES', path='studiolights/world')
CASES = ("hdri", "hdri_rotated", "sky")


def hdri_path() -> str:
    return os.path.join(bpy.utils.system_resource("DATAFILES", path="studiolights/world"), HDRI)


def sphere_scene(scene) -> None:
    """The sphere at the origin and the camera at -Y looking at it (+Z up), no lights."""
    ball = bmesh_object(scene, "WorldSphere", lambda bm: bmesh.ops.create_uvsphere(
        bm, u_segments=96, v_segments=48, radius=1.0))
    ball.data.shade_smooth()
    ball.data.materials.append(white_diffuse("WorldWhite"))
    data = bpy.data.cameras.new("WorldCamera")
    data.type, data.ortho_scale = "ORTHO", SCALE
    camera = bpy.data.objects.new("WorldCamera", data)
    camera.location = (0.0, -5.0, 0.0)
    camera.rotation_euler = (math.pi / 2.0, 0.0, 0.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.shaderdemo.light_units = "BLENDER"
    scene.shaderdemo.use_background_override = False


def environment_world(name: str = "WorldHDRI", rotation_z: float = 0.0, strength: float = 1.0, image=None):
    """A World of the studio HDRI (or `image`) through Texture Coordinate > Mapping (rotation about Z)."""
    world = new_world(name)
    tree = world.node_tree
    background = tree.nodes["Background"]
    background.inputs["Strength"].default_value = strength
    env = tree.nodes.new("ShaderNodeTexEnvironment")
    env.image = image if image is not None else bpy.data.images.load(hdri_path(), check_existing=True)
    if rotation_z:
        coords = tree.nodes.new("ShaderNodeTexCoord")
        mapping = tree.nodes.new("ShaderNodeMapping")
        mapping.inputs["Rotation"].default_value = (0.0, 0.0, rotation_z)
        tree.links.new(coords.outputs["Generated"], mapping.inputs["Vector"])
        tree.links.new(mapping.outputs["Vector"], env.inputs["Vector"])
    tree.links.new(env.outputs["Color"], background.inputs["Color"])
    return world


def sky_world(name: str = "WorldSky"):
    """A World of a Sky Texture with every setting at Blender's default (its default sky type)."""
    world = new_world(name)
    tree = world.node_tree
    sky = tree.nodes.new("ShaderNodeTexSky")
    tree.links.new(sky.outputs["Color"], tree.nodes["Background"].inputs["Color"])
    return world


def case_world(case: str):
    if case == "hdri":
        return environment_world()
    if case == "hdri_rotated":
        return environment_world("WorldHDRIRotated", rotation_z=math.radians(90.0))
    return sky_world()


def sphere_mask(size: int = SIZE, inner: float = 0.95) -> np.ndarray:
    """(size, size) True on pixels whose centre sees the sphere within `inner` of its radius (no edge)."""
    centres = ((np.arange(size) + 0.5) / size * 2.0 - 1.0) * SCALE / 2.0
    x, z = np.meshgrid(centres, centres)
    return x * x + z * z < inner * inner


def sphere_errors(ours, eevee, mask) -> dict:
    """Relative errors over the sphere: of the mean colour, and per pixel (luminance) median and 95 %."""
    ours, eevee = np.asarray(ours, dtype=np.float64)[..., :3], np.asarray(eevee, dtype=np.float64)[..., :3]
    mean_ours, mean_eevee = ours[mask].mean(axis=0), eevee[mask].mean(axis=0)
    luminance = np.array([0.2126, 0.7152, 0.0722])
    per_pixel = np.abs(ours[mask] @ luminance - eevee[mask] @ luminance) / np.maximum(eevee[mask] @ luminance, 1e-6)
    return {"mean_ours": mean_ours.tolist(), "mean_eevee": mean_eevee.tolist(),
            "mean_error": float(np.max(np.abs(mean_ours - mean_eevee) / np.maximum(mean_eevee, 1e-6))),
            "pixel_median": float(np.median(per_pixel)), "pixel_p95": float(np.percentile(per_pixel, 95))}
