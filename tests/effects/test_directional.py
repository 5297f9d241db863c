"""Directional lights: GPU output against the float64 reference of the same equation."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.scenes import BACKGROUND, cube, link, material, mesh_object, ortho_camera, ortho_pixel_centres, sphere, sun, unit

from shaderdemo_addon.effects.lit import shade_reference
from shaderdemo_addon.scene.lights import SunLight

SIZE = 128
SCALE = 2.4
BASE = np.array([0.9, 0.7, 0.5])
# The sphere is a 128x64 UV sphere: interpolated normals differ from the analytic sphere's
# by up to ~1e-3 rad, which moves N.L by a few 1e-3; 8e-3 absolute also covers RGBA32F rounding.
TOLERANCE = 8e-3
SUNS = [("Red", (1.0, 0.2, 0.1), (1.0, 0.3, 0.8), 0.9),
        ("Green", (0.1, 1.0, 0.3), (-0.8, 0.5, 0.6), 0.7),
        ("Blue", (0.2, 0.3, 1.0), (0.0, -1.0, 0.4), 1.2)]


def analytic_sphere(scale=SCALE, size=SIZE):
    x, y = ortho_pixel_centres(size, size, scale)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1.0 - r2, 0.0, None))], axis=-1)
    return normals, r2


def sun_snapshots(specs):
    return [SunLight(name, unit(d), np.array(c) * s) for name, c, d, s in specs]


def lit_sphere_scene(scene, suns=SUNS):
    ortho_camera(scene, SCALE)
    sphere(scene, color=(*BASE, 1.0))
    for name, color, direction, strength in suns:
        sun(scene, name, color, direction, strength)
    scene.render.resolution_x = scene.render.resolution_y = SIZE


def test_sphere_under_three_suns_matches_reference(addon, scene):
    lit_sphere_scene(scene)
    image = addon.render_image(scene)
    normals, r2 = analytic_sphere()
    expected = shade_reference(normals, BASE, sun_snapshots(SUNS), ambient=[0.2] * 3)
    inside = r2 < 0.9**2
    error = np.abs(image[..., :3] - expected)[inside]
    assert error.max() < TOLERANCE, f"max error {error.max():.2e}"
    assert error.mean() < 1e-3
    outside = r2 > 1.05**2
    assert np.allclose(image[outside], BACKGROUND, atol=1e-6)
    assert np.isfinite(image).all()


def test_hdr_mode_keeps_values_above_one(addon, scene):
    strong = [(n, c, d, s * 4.0) for n, c, d, s in SUNS]
    lit_sphere_scene(scene, strong)
    scene.shaderdemo.saturate = False
    image = addon.render_image(scene)
    normals, r2 = analytic_sphere()
    expected = shade_reference(normals, BASE, sun_snapshots(strong), [0.2] * 3, saturate=False)
    inside = r2 < 0.9**2
    assert image[..., :3][inside].max() > 1.5
    assert (np.abs(image[..., :3] - expected)[inside] / np.maximum(expected[inside], 1.0)).max() < TOLERANCE


def test_lit_side_brighter_than_dark_side(addon, scene):
    ortho_camera(scene, SCALE)
    sphere(scene)
    sun(scene, "Key", (1.0, 1.0, 1.0), (1.0, 0.0, 0.0))
    image = addon.render_image(scene, SIZE, SIZE)
    lit, dark = image[SIZE // 2, SIZE // 2 + 30, 0], image[SIZE // 2, SIZE // 2 - 30, 0]
    assert lit > 0.6 and dark == pytest.approx(0.2 * 0.8, abs=1e-4)  # dark side: ambient x base


def test_twenty_suns_in_one_pass(addon, scene):
    rng = np.random.default_rng(7)
    specs = [(f"Sun{i}", tuple(rng.uniform(0, 1, 3)), tuple(rng.normal(size=3)), 0.08) for i in range(20)]
    lit_sphere_scene(scene, specs)
    image = addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["suns"] == 20 and stats["draw_calls"] == 1
    normals, r2 = analytic_sphere()
    expected = shade_reference(normals, BASE, sun_snapshots(specs), [0.2] * 3)
    assert np.abs(image[..., :3] - expected)[r2 < 0.81].max() < TOLERANCE


def test_flat_shaded_cube_has_one_exact_colour_per_face(addon, scene):
    ortho_camera(scene, 3.0)
    ob = cube(scene, size=1.2, color=(1.0, 1.0, 1.0, 1.0))
    ob.rotation_euler = (0.6, 0.5, 0.8)
    light = sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, 0.5, 1.0), 0.6)
    image = addon.render_image(scene, SIZE, SIZE)
    bpy.context.view_layer.update()
    rotation = np.array(ob.matrix_world.to_3x3())
    face_normals = rotation @ np.array([[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]]).T
    visible = face_normals.T[face_normals[2] > 0.05]
    to_light = unit(np.array(light.matrix_world.to_3x3().col[2]))
    expected = {round(float(min(0.2 + 0.6 * max(n @ to_light, 0.0), 1.0)), 4) for n in visible}
    on_cube = np.any(np.abs(image[..., :3] - BACKGROUND[:3]) > 1e-3, axis=-1)
    values, counts = np.unique(np.round(image[..., 0][on_cube].astype(np.float64), 4), return_counts=True)
    main = sorted(values[counts > 50].tolist())  # edge pixels may blend; faces are large
    assert len(visible) == 3 and len(main) == len(expected)
    assert np.allclose(main, sorted(expected), atol=1.5e-4)


def test_custom_split_normals_are_used(addon, scene):
    ortho_camera(scene, 2.4)
    mesh = bpy.data.meshes.new("Tilted")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    tilted = unit((0.6, 0.0, 0.8))
    mesh.normals_split_custom_set([tuple(tilted)] * 4)
    mesh.materials.append(material("White", (1.0, 1.0, 1.0, 1.0)))
    link(scene, "Tilted", mesh)
    light_dir = unit((1.0, 0.0, 0.3))
    sun(scene, "Side", (1.0, 1.0, 1.0), light_dir, 0.5)
    image = addon.render_image(scene, 32, 32)
    expected = 0.2 + 0.5 * float(tilted @ light_dir)  # face normal (0, 0, 1) would give 0.2 + 0.5 x 0.287
    assert image[16, 16, 0] == pytest.approx(expected, abs=1e-4)


def test_image_texture_is_the_base_colour_and_unlit_ignores_lights(addon, scene):
    """The image is the base colour (as EEVEE and Workbench's Texture mode show it), not multiplied by
    the Viewport Display colour (issue 25, finding 3: a texel of 0.5 rendered 0.40)."""
    ortho_camera(scene, 2.4)
    texture_image = bpy.data.images.new("TestTexture", 4, 4, float_buffer=True)
    texel = (0.5, 0.25, 1.0, 1.0)
    texture_image.pixels.foreach_set(np.tile(texel, 16).astype(np.float32))
    mat = material("Textured", (0.8, 0.6, 0.4, 1.0))
    if mat.node_tree is None:
        mat.use_nodes = True
    bsdf = mat.node_tree.nodes["Principled BSDF"]
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = texture_image
    mat.node_tree.links.new(tex.outputs["Color"], bsdf.inputs["Base Color"])
    left = mesh_object(scene, "Left", lambda bm: None)
    for ob, x in ((left, -0.6),):
        ob.data.from_pydata([(-0.5, -0.5, 0), (0.5, -0.5, 0), (0.5, 0.5, 0), (-0.5, 0.5, 0)], [], [(0, 1, 2, 3)])
        ob.data.uv_layers.new()
        ob.data.materials.clear()
        ob.data.materials.append(mat)
        ob.location.x = x
    right = left.copy()
    right.data = left.data.copy()
    right.location.x = 0.6
    right.shaderdemo.shading_model = "UNLIT"
    scene.collection.objects.link(right)
    sun(scene, "Top", (1.0, 1.0, 1.0), (0.0, 0.0, 1.0), 0.5)
    image = addon.render_image(scene, 64, 32)
    lit_expected = np.clip(0.2 + 0.5, 0, 1) * np.array(texel[:3])
    assert np.allclose(image[16, 16 - 6, :3], lit_expected, atol=1e-3)
    assert np.allclose(image[16, 48 + 6, :3], np.array(texel[:3]), atol=1e-3)
    bpy.data.images.remove(texture_image)


def test_text_and_curves_draw_as_their_evaluated_mesh(addon, scene):
    ortho_camera(scene, 4.0)
    text = bpy.data.curves.new("Label", "FONT")
    text.body = "Hi"
    text.size = 2.0
    link(scene, "Label", text).location = (-1.0, -0.5, 0.0)
    sun(scene, "Top", (1.0, 1.0, 1.0), (0.0, 0.0, 1.0))
    image = addon.render_image(scene, 64, 64)
    covered = np.any(np.abs(image[..., :3] - BACKGROUND[:3]) > 0.05, axis=-1).mean()
    assert covered > 0.02  # "Hi" at size 2 covers about 5% of the frame
    assert addon.last_frame_stats()["objects"] == 1


def test_srgb_byte_texture_is_linearised(addon, scene):
    ortho_camera(scene, 2.4)
    picture = bpy.data.images.new("ByteTexture", 2, 2)  # 8-bit, sRGB colour space
    picture.pixels.foreach_set(np.tile((0.5, 0.5, 0.5, 1.0), 4).astype(np.float32))
    mat = material("ByteTextured", (1.0, 1.0, 1.0, 1.0))
    if mat.node_tree is None:
        mat.use_nodes = True
    tex = mat.node_tree.nodes.new("ShaderNodeTexImage")
    tex.image = picture
    mat.node_tree.links.new(tex.outputs["Color"], mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"])
    quad = mesh_object(scene, "Quad", lambda bm: None)
    quad.data.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    quad.data.uv_layers.new()
    quad.data.materials.clear()
    quad.data.materials.append(mat)
    quad.shaderdemo.shading_model = "UNLIT"
    image = addon.render_image(scene, 16, 16)
    srgb_half = ((0.5 + 0.055) / 1.055) ** 2.4  # 8-bit 128/255 is stored; linear ~0.2158
    assert image[8, 8, 0] == pytest.approx(srgb_half, abs=5e-3)
    bpy.data.images.remove(picture)
