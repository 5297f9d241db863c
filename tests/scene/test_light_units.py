"""Light units: the Blender units match EEVEE on a white plane, the Original units keep the demo
program's numbers, the World gives the ambient, and Blender's startup scene is shaded, not clipped."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from mathutils import Vector
from mathutils.bvhtree import BVHTree

from helpers.scenes import in_blender_units, remove_light
from helpers import light_unit_cases as cases
from helpers import principled_cases
from shaderdemo_addon.effects.lit.principled_reference import principled_reference

from shaderdemo_addon.core import compat

# EEVEE's value at the plane's origin for every case of light_unit_cases.py: 8x8 renders, 1 sample,
# read from 32-bit EXR. EEVEE's half-float light buffers quantise them (0.318310 -> 0.318359).
EEVEE = {  # benchmarks/eevee_light_units.py on Blender 5.0.1, llvmpipe (run once; EEVEE is not run here)
    'sun 1, 0 deg': 0.318359,
    'sun 1, 30 deg': 0.275391,
    'sun 1, 60 deg': 0.15918,
    'sun 3, 0 deg': 0.955078,
    'sun 3, 30 deg': 0.826172,
    'sun 3, 60 deg': 0.477539,
    'sun 5, 0 deg': 1.58984,
    'sun 5, 30 deg': 1.37891,
    'sun 5, 60 deg': 0.794922,
    'point 100 W at 2 m, 0 deg': 0.632812,
    'point 100 W at 2 m, 30 deg': 0.54834,
    'point 100 W at 2 m, 60 deg': 0.316528,
    'point 100 W at 5 m, 0 deg': 0.101318,
    'point 100 W at 5 m, 30 deg': 0.087738,
    'point 100 W at 5 m, 60 deg': 0.0506592,
    'point 100 W at 10 m, 0 deg': 0.0253296,
    'point 100 W at 10 m, 30 deg': 0.0219345,
    'point 100 W at 10 m, 60 deg': 0.0126619,
    'point 1000 W at 2 m, 0 deg': 6.32812,
    'point 1000 W at 2 m, 30 deg': 5.48535,
    'point 1000 W at 2 m, 60 deg': 3.16699,
    'point 1000 W at 5 m, 0 deg': 1.01172,
    'point 1000 W at 5 m, 30 deg': 0.877686,
    'point 1000 W at 5 m, 60 deg': 0.506592,
    'point 1000 W at 10 m, 0 deg': 0.25293,
    'point 1000 W at 10 m, 30 deg': 0.219299,
    'point 1000 W at 10 m, 60 deg': 0.126587,
    'point 2500 W at 2 m, 0 deg': 15.8438,
    'point 2500 W at 2 m, 30 deg': 13.7109,
    'point 2500 W at 2 m, 60 deg': 7.91528,
    'point 2500 W at 5 m, 0 deg': 2.53125,
    'point 2500 W at 5 m, 30 deg': 2.19434,
    'point 2500 W at 5 m, 60 deg': 1.26648,
    'point 2500 W at 10 m, 0 deg': 0.632812,
    'point 2500 W at 10 m, 30 deg': 0.548828,
    'point 2500 W at 10 m, 60 deg': 0.316528,
    'spot 100 W at 2 m, 0 deg': 0.632812,
    'spot 100 W at 2 m, 30 deg': 0.54834,
    'spot 100 W at 2 m, 60 deg': 0.316528,
    'spot 100 W at 5 m, 0 deg': 0.101318,
    'spot 100 W at 5 m, 30 deg': 0.087738,
    'spot 100 W at 5 m, 60 deg': 0.0506592,
    'spot 100 W at 10 m, 0 deg': 0.0253296,
    'spot 100 W at 10 m, 30 deg': 0.0219345,
    'spot 100 W at 10 m, 60 deg': 0.0126619,
    'spot 1000 W at 2 m, 0 deg': 6.32812,
    'spot 1000 W at 2 m, 30 deg': 5.48535,
    'spot 1000 W at 2 m, 60 deg': 3.16699,
    'spot 1000 W at 5 m, 0 deg': 1.01172,
    'spot 1000 W at 5 m, 30 deg': 0.877686,
    'spot 1000 W at 5 m, 60 deg': 0.506592,
    'spot 1000 W at 10 m, 0 deg': 0.25293,
    'spot 1000 W at 10 m, 30 deg': 0.219299,
    'spot 1000 W at 10 m, 60 deg': 0.126587,
    'spot 2500 W at 2 m, 0 deg': 15.8438,
    'spot 2500 W at 2 m, 30 deg': 13.7109,
    'spot 2500 W at 2 m, 60 deg': 7.91528,
    'spot 2500 W at 5 m, 0 deg': 2.53125,
    'spot 2500 W at 5 m, 30 deg': 2.19434,
    'spot 2500 W at 5 m, 60 deg': 1.26648,
    'spot 2500 W at 10 m, 0 deg': 0.632812,
    'spot 2500 W at 10 m, 30 deg': 0.548828,
    'spot 2500 W at 10 m, 60 deg': 0.316528,
    'spot 1000 W at 5 m, 0 deg, cone centre': 1.01172,
    'spot 1000 W at 5 m, 0 deg, cone half-way': 1.01172,
    'spot 1000 W at 5 m, 0 deg, cone blend edge': 1.01172,
    'spot 1000 W at 5 m, 0 deg, cone mid-blend': 0.506714,
    'spot 1000 W at 5 m, 0 deg, cone outer blend': 0.158447,
}
# The uniform World of the benchmark (colour (0.2, 0.3, 0.4), strength 1.5) on the plane, per channel.
# EEVEE keeps the World's light in an 11/11/10-bit float probe (6-bit mantissa): 0.3 -> 0.296875,
# 0.6 -> 0.59375, so it reads up to 1.04 % below the exact C x albedo we give.
EEVEE_WORLD = (0.296875, 0.449219, 0.59375)
WORLD_TOLERANCE = 0.011


@pytest.fixture
def units_plane(scene):
    """The benchmark's white plane and tiny camera in the fixture's scene, in the Blender units."""
    cases.plane_scene(scene)
    return in_blender_units(scene)


def origin_value(addon, scene) -> np.ndarray:
    image = addon.render_image(scene)
    return image[..., :3].reshape(-1, 3).mean(axis=0)


def test_blender_units_match_eevee_within_one_percent(addon, units_plane):
    """Every sun, point and spot case (three strengths or powers, three distances, three incidence
    angles; a spot's cone centre, half-way, blend start, mid-blend and near its rim) within 1 % of EEVEE."""
    worst = 0.0
    for case in cases.cases():
        light = cases.add_light(units_plane, case)
        value = origin_value(addon, units_plane)
        remove_light(light)
        expected = EEVEE[case["label"]]
        assert np.ptp(value) < 1e-6 * max(expected, 1.0)  # white light: grey
        ratio = float(value.mean()) / expected
        assert abs(ratio - 1.0) < 0.01, (case["label"], float(value.mean()), expected)
        assert abs(float(value.mean()) - cases.analytic(case)) < 1e-4 * max(1.0, cases.analytic(case))  # float32
        worst = max(worst, abs(ratio - 1.0))
    assert worst < 0.002, worst  # measured: 0.15 %, EEVEE's own half-float rounding


def test_uniform_world_is_the_ambient_and_the_background(addon, units_plane):
    world = units_plane.world
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.2, 0.3, 0.4, 1.0)
    background.inputs["Strength"].default_value = 1.5
    world.color = (0.9, 0.0, 0.9)  # the viewport colour is not what EEVEE lights with when there are nodes
    value = origin_value(addon, units_plane)
    assert np.allclose(value, (0.3, 0.45, 0.6), atol=1e-6)
    assert np.all(np.abs(value / EEVEE_WORLD - 1.0) < WORLD_TOLERANCE)
    assert not addon.last_frame_stats()["warnings"]
    camera = units_plane.camera
    camera.location.z, camera.data.clip_end = 50.0, 20.0  # the plane beyond the far clip: the background
    assert np.allclose(origin_value(addon, units_plane), (0.3, 0.45, 0.6), atol=1e-6)


def test_textured_or_empty_world(addon, units_plane):
    """A World that is not one colour (here a Noise Texture) is baked by Cycles and lights by its
    harmonics (tests/effects/test_world_light.py), not by its viewport colour; a World whose output
    has nothing connected is black, as EEVEE renders it; no World: no ambient."""
    world = units_plane.world
    tree = world.node_tree
    background = tree.nodes["Background"]
    sky = tree.nodes.new("ShaderNodeTexNoise")
    tree.links.new(sky.outputs["Color"], background.inputs["Color"])
    world.color = (0.05, 0.1, 0.2)
    assert np.allclose(origin_value(addon, units_plane), 0.5, atol=0.05)  # the noise's mean, about 0.5
    stats = addon.last_frame_stats()
    assert stats["world_light"]["kind"] == "BAKE" and not stats["warnings"]
    for link in list(tree.links):
        tree.links.remove(link)
    assert np.allclose(origin_value(addon, units_plane), 0.0, atol=1e-7)
    units_plane.world = None
    assert np.allclose(origin_value(addon, units_plane), 0.0, atol=1e-7)


def test_original_units_keep_the_demo_program_numbers(addon, units_plane):
    """Original: a sun gives colour x strength x N.L, a 1000 W point light the original fall-off
    (no decay: 1000 / (4 pi^2) = 25.3), the Ambient colour (0.2), clamped when Saturate is on."""
    units_plane.shaderdemo.light_units = "ORIGINAL"
    units_plane.shaderdemo.saturate = False
    sun = cases.add_light(units_plane, dict(kind="SUN", energy=3.0, distance=0.0, incidence=60.0, off_axis=0.0))
    assert np.allclose(origin_value(addon, units_plane), 0.2 + 3.0 * 0.5, atol=1e-5)
    units_plane.shaderdemo.saturate = True
    assert np.allclose(origin_value(addon, units_plane), 1.0, atol=1e-6)
    remove_light(sun)
    units_plane.shaderdemo.saturate = False
    for distance in (3.0, 5.0):
        point = cases.add_light(units_plane, dict(kind="POINT", energy=1000.0, distance=distance, incidence=0.0,
                                                  off_axis=0.0))
        assert np.allclose(origin_value(addon, units_plane), 0.2 + 1000.0 / (4 * math.pi**2), rtol=1e-5)
        point.data.shaderdemo.local_lights.falloff = "INVERSE_SQUARE"  # the per-light choice holds in either units
        assert np.allclose(origin_value(addon, units_plane), 0.2 + 1000.0 / (4 * math.pi**2 * distance**2),
                           rtol=1e-5)
        remove_light(point)


def test_the_fall_off_choice_stays_per_light(addon, units_plane):
    """In the Blender units a light left at 'Light Units' falls off by the inverse square; one set to
    Original keeps the original fall-off."""
    point = cases.add_light(units_plane, dict(kind="POINT", energy=1000.0, distance=5.0, incidence=0.0, off_axis=0.0))
    assert point.data.shaderdemo.local_lights.falloff == "UNITS"
    assert np.allclose(origin_value(addon, units_plane), EEVEE["point 1000 W at 5 m, 0 deg"], rtol=0.01)
    point.data.shaderdemo.local_lights.falloff = "ORIGINAL"
    assert np.allclose(origin_value(addon, units_plane), 1000.0 / (4 * math.pi**2), rtol=1e-5)
    units_plane.shaderdemo.saturate = True  # Saturate belongs to the Original units: Blender's stay HDR
    assert origin_value(addon, units_plane).min() > 25.0


def test_units_of_new_demo_and_old_scenes(addon):
    """New scenes are in the Blender units; demo scenes are built in the Original units; a demo scene
    saved before the setting existed (no stored value) reads as Original, and loading sets it."""
    from shaderdemo_addon import demos
    from shaderdemo_addon.blender import handlers
    from shaderdemo_addon.scene import light_units

    fresh = bpy.data.scenes.new("units_fresh")
    try:
        assert fresh.shaderdemo.light_units == "BLENDER" == light_units.scene_light_units(fresh)
        fresh[demos.DEMO_KEY] = "SHADOWS"  # as a demo scene saved by an earlier version carries
        assert light_units.scene_light_units(fresh) == "ORIGINAL"
        assert fresh.shaderdemo.light_units == "BLENDER"  # not yet stored ...
        handlers.on_load()
        assert fresh.shaderdemo.light_units == "ORIGINAL"  # ... until a file load writes it
        fresh.shaderdemo.light_units = "BLENDER"  # a user's later choice wins over the demo mark
        handlers.on_load()
        assert light_units.scene_light_units(fresh) == "BLENDER"
    finally:
        bpy.data.scenes.remove(fresh)
    demo = demos.demo_scene("DIRECTIONAL_LIGHTS")
    assert demo.shaderdemo.light_units == "ORIGINAL"


def camera_rays(depsgraph, camera, width, height):
    """World origin and unit direction of the ray through every pixel centre (row 0 at the top)."""
    projection = np.array(camera.calc_matrix_camera(depsgraph, x=width, y=height))
    world = np.array(camera.matrix_world)
    inverse = world @ np.linalg.inv(projection)
    xs = (np.arange(width) + 0.5) / width * 2 - 1
    ys = 1 - (np.arange(height) + 0.5) / height * 2
    x, y = np.meshgrid(xs, ys)
    near = np.stack([x, y, -np.ones_like(x), np.ones_like(x)], axis=-1) @ inverse.T
    far = np.stack([x, y, np.ones_like(x), np.ones_like(x)], axis=-1) @ inverse.T
    near, far = near[..., :3] / near[..., 3:], far[..., :3] / far[..., 3:]
    direction = far - near
    return near, direction / np.linalg.norm(direction, axis=-1, keepdims=True)


def test_blender_startup_scene_is_shaded_not_clipped(addon):
    """Blender's own startup scene (grey cube, 1000 W point light, grey World) with the engine switched
    to Shader Demo: every cube pixel against Blender's units evaluated per pixel (ray cast from the
    camera, base x (World + power / (4 pi^2 d^2) x N.L)); the two lit faces differ, neither reaches
    the base colour; the face the light cannot see shows the World's ambient alone."""
    scene = bpy.data.scenes["Scene"]  # loaded by `import bpy`; no test changes it
    assert {ob.name for ob in scene.objects} == {"Cube", "Light", "Camera"}
    assert scene.render.engine == compat.EEVEE_ENGINE and scene.shaderdemo.get("light_units") is None
    width, height = 160, 90
    scene.shaderdemo.sampling.render_samples = 1  # the reference is per pixel centre: one unjittered sample
    try:
        image = addon.render_image(scene, width, height)
    finally:
        scene.shaderdemo.sampling.property_unset("render_samples")  # the startup scene as it was
    assert scene.render.engine == compat.EEVEE_ENGINE  # render_image switches to us and back
    depsgraph = addon.blender.render_api.evaluated_depsgraph(scene)
    cube, light, camera = (scene.objects[n].evaluated_get(depsgraph) for n in ("Cube", "Light", "Camera"))
    mesh = cube.data
    tree = BVHTree.FromPolygons([cube.matrix_world @ v.co for v in mesh.vertices], [p.vertices[:] for p in mesh.polygons])
    origins, directions = camera_rays(depsgraph, camera, width, height)
    hit = np.zeros((height, width), bool)
    position = np.zeros((height, width, 3))
    normal = np.zeros((height, width, 3))
    for row in range(height):
        for col in range(width):
            location, face_normal, _index, _distance = tree.ray_cast(Vector(origins[row, col]), Vector(directions[row, col]))
            if location is not None:
                hit[row, col], position[row, col], normal[row, col] = True, location, face_normal
    world = np.array(scene.world.node_tree.nodes["Background"].inputs["Color"].default_value[:3])
    base = np.array(cube.active_material.diffuse_color[:3])
    to_light = np.array(light.matrix_world.translation) - position
    distance = np.linalg.norm(to_light, axis=-1)
    n_dot_l = np.clip(np.sum(normal * to_light, axis=-1) / np.maximum(distance, 1e-9), 0.0, None)
    irradiance = light.data.energy / (4 * math.pi**2 * distance**2) * n_dot_l
    lambert = base * (world + irradiance[..., None] * np.array(light.data.color))
    # its default Principled material: the diffuse less what the specular reflects, plus the GGX highlight
    snapshot = principled_cases.snapshot_of(scene, width, height)
    view = -directions / np.linalg.norm(directions, axis=-1, keepdims=True)
    expected = principled_reference(normal, position, view, base, snapshot.objects[0].material(0).bsdf,
                                    snapshot.suns, snapshot.local_lights, world)
    assert 0.9 < float(np.mean(expected[hit] / np.maximum(lambert[hit], 1e-6))) < 1.05
    # away from the silhouette and the cube's edges (where a pixel centre may fall on either face)
    same = hit.copy()
    for axis in (0, 1):
        for shift in (1, -1):
            same &= np.roll(hit, shift, axis) & (np.abs(np.roll(normal, shift, axis) - normal).max(axis=-1) < 1e-6)
    assert same.sum() > 1500
    assert np.abs(image[..., :3] - expected)[same].max() < 2e-4  # float32 GGX and the table's bilinear lookup
    assert np.allclose(image[~hit][:, :3], world, atol=1e-6)  # the World as background
    faces = {name: same & (np.abs(normal - axis).max(axis=-1) < 1e-6) for name, axis in
             (("top", (0, 0, 1)), ("+x", (1, 0, 0)), ("-y", (0, -1, 0)))}
    top, side, dark = (image[..., 0][faces[name]] for name in ("top", "+x", "-y"))
    assert min(len(top), len(side), len(dark)) > 200
    assert top.mean() - side.mean() > 0.1 and side.mean() > 0.15  # told apart, and both lit
    assert max(top.max(), side.max()) < 0.9 * base[0]  # not clipped to the base colour
    # the World alone: its diffuse and its reflection (a uniform World's, within 3 % of the diffuse alone)
    assert np.allclose(dark, expected[..., 0][faces["-y"]], atol=2e-4)
    assert np.allclose(dark, base[0] * world[0], rtol=0.03)


def test_the_panel_shows_the_units_and_where_the_ambient_comes_from(addon, units_plane):
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    background = units_plane.world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (0.25, 0.5, 1.0, 1.0)
    labels = drawn_labels(ui.VIEW3D_PT_shaderdemo_scene, units_plane)
    assert "Ambient from the World: 0.25, 0.5, 1" in labels
    units_plane.shaderdemo.light_units = "ORIGINAL"  # the Ambient and Saturate settings instead
    assert not any(label.startswith("Ambient from the World") for label in drawn_labels(ui.VIEW3D_PT_shaderdemo_scene,
                                                                                         units_plane))
