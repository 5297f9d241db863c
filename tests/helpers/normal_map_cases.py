"""Normal Map and Bump scenes as a user builds them (benchmarks/eevee_normal_maps.py renders them with
EEVEE into tests/data/eevee_normal_maps.npz; tests/effects/test_normal_maps.py with ours): a UV sphere,
or a cylinder whose caps are n-gons seen from above, under a tilted sun of strength pi (Blender light
units: a diffuse albedo renders as itself x N.L), a black World, a Principled BSDF (0.8, roughness 1, no
specular) whose Normal comes from a Normal Map or a Bump of a generated 64x64 Non-Color image."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np

from .scenes import black_world

SIZE = 64
SUN_TO_LIGHT = (0.45, 0.35, 0.82)
CASES = {  # name -> what differs from a tangent-space map on the sphere at strength 1
    "tangent": {},
    "tangent half strength": {"strength": 0.5},
    "tangent directx": {"convention": "DIRECTX"},
    "tangent mirrored": {"scale": (-1.0, 1.0, 1.0)},
    "tangent n-gon caps": {"mesh": "cylinder"},
    "object space": {"space": "OBJECT"},
    "world space": {"space": "WORLD"},
    "bump": {"node": "BUMP"},
    "bump inverted": {"node": "BUMP", "invert": True},
    "bump alpha": {"node": "BUMP", "height": "Alpha"},
    "bump mirrored": {"node": "BUMP", "scale": (-1.0, 1.0, 1.0)},
    "no normal input": {"node": None},
}


def height_field(size: int = SIZE) -> np.ndarray:
    """(size, size) heights in [0, 1]: ridges in u and v, so every tangent direction is tilted somewhere."""
    u = (np.arange(size) + 0.5) / size
    return 0.5 + 0.25 * np.sin(2 * math.pi * 3 * u)[None, :] + 0.25 * np.sin(2 * math.pi * 2 * u)[:, None]


def tangent_colors(size: int = SIZE, slope: float = 0.6) -> np.ndarray:
    """(size, size, 3) a tangent-space map of height_field's slopes, encoded 0.5 + 0.5 n."""
    h = height_field(size)
    dv, du = np.gradient(h * size * slope / (2 * math.pi * 3))
    n = np.stack([-du, -dv, np.ones_like(h)], axis=-1)
    return 0.5 + 0.5 * n / np.linalg.norm(n, axis=-1, keepdims=True)


def new_image(name: str, rgba: np.ndarray, float_buffer: bool = True):
    """A Non-Color image of (size, size, 4) pixels, row 0 at the bottom as Blender stores them: float, or
    8 bits a channel (exact texels for pixels of k / 255)."""
    image = bpy.data.images.new(name, rgba.shape[1], rgba.shape[0], alpha=True, float_buffer=float_buffer)
    image.colorspace_settings.name = "Non-Color"
    image.pixels.foreach_set(np.ascontiguousarray(rgba, np.float32).ravel())
    image.pack()
    return image


def case_image(case: dict):
    if case.get("node", "NORMAL_MAP") == "BUMP":
        h = height_field()
        alpha = case.get("height") == "Alpha"
        rgba = np.stack([np.full_like(h, 0.3) if alpha else h] * 3 + [h if alpha else np.ones_like(h)], axis=-1)
        return new_image("BumpHeight", rgba)
    colors = tangent_colors()
    if case.get("convention") == "DIRECTX":
        colors[..., 1] = 1.0 - colors[..., 1]
    return new_image("NormalColors", np.concatenate([colors, np.ones(colors.shape[:2] + (1,))], axis=-1))


def normal_material(case: dict):
    """The Principled material whose Normal the case's node feeds (Blender's own nodes, linked as in
    the Shader Editor)."""
    material = bpy.data.materials.new("NormalMapped")
    if material.node_tree is None:
        material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    principled = nodes["Principled BSDF"]
    principled.inputs["Base Color"].default_value = (0.8, 0.8, 0.8, 1.0)
    principled.inputs["Roughness"].default_value = 1.0
    principled.inputs["Specular IOR Level"].default_value = 0.0
    kind = case.get("node", "NORMAL_MAP")
    if kind is None:
        return material
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = case_image(case)
    if kind == "BUMP":
        bump = nodes.new("ShaderNodeBump")
        bump.invert = bool(case.get("invert", False))
        bump.inputs["Distance"].default_value = 0.05
        links.new(texture.outputs[case.get("height", "Color")], bump.inputs["Height"])
        links.new(bump.outputs["Normal"], principled.inputs["Normal"])
        return material
    normal_map = nodes.new("ShaderNodeNormalMap")
    normal_map.space = case.get("space", "TANGENT")
    if "convention" in case:
        normal_map.convention = case["convention"]
    normal_map.inputs["Strength"].default_value = case.get("strength", 1.0)
    links.new(texture.outputs["Color"], normal_map.inputs["Color"])
    links.new(normal_map.outputs["Normal"], principled.inputs["Normal"])
    return material


def available(case: dict) -> bool:
    """Whether this Blender has what the case sets (a Normal Map's Convention is new in 5.0)."""
    return "convention" not in case or "convention" in bpy.types.ShaderNodeNormalMap.bl_rna.properties


def build(scene, name: str) -> None:
    """The case's object, camera, sun and World in `scene` (empty, Blender light units)."""
    case = CASES[name]
    mesh = bpy.data.meshes.new("NormalMapMesh")
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")  # calc_uvs fills the mesh's UV layer, which it does not make
    if case.get("mesh") == "cylinder":
        bmesh.ops.create_cone(bm, cap_ends=True, cap_tris=False, segments=24, radius1=1.0, radius2=1.0, depth=1.0,
                              calc_uvs=True)
    else:
        bmesh.ops.create_uvsphere(bm, u_segments=48, v_segments=24, radius=1.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    if case.get("mesh") != "cylinder":
        mesh.shade_smooth()
    mesh.materials.append(normal_material(case))
    ob = bpy.data.objects.new("NormalMapped", mesh)
    ob.scale = case.get("scale", (1.0, 1.0, 1.0))
    ob.rotation_euler = (0.3, 0.0, 0.4)
    scene.collection.objects.link(ob)
    camera_data = bpy.data.cameras.new("NormalMapCamera")
    camera_data.type, camera_data.ortho_scale = "ORTHO", 2.4
    camera = bpy.data.objects.new("NormalMapCamera", camera_data)
    camera.location = (0.0, 0.0, 10.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    sun_data = bpy.data.lights.new("NormalMapSun", "SUN")
    sun_data.energy = math.pi
    sun_data.use_shadow = False
    sun = bpy.data.objects.new("NormalMapSun", sun_data)
    sun.rotation_euler = (0.0, 0.0, 0.0)
    sun.rotation_mode = "QUATERNION"
    from mathutils import Vector

    sun.rotation_quaternion = Vector(SUN_TO_LIGHT).normalized().to_track_quat("Z", "Y")
    scene.collection.objects.link(sun)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"
    scene.render.film_transparent = True
    black_world(scene, "NormalMapBlack")
