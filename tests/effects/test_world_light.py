"""The World as light: an Environment Texture (its Mapping) and the default Sky Texture light a white
diffuse sphere as EEVEE does (tests/data/eevee_world_light.*, benchmarks/eevee_world_light.py), the
GPU's ambient equals the float64 harmonics (scene/world_maps.py) and its background the World's map
along each view ray; the harmonics themselves against analytic integrals; and the hard cases: a black
World, an image of NaN/Inf/huge values, a missing image (magenta, warned), strength 0, a World with no
nodes, a transparent film, a uniform World (no maps, no cost)."""

from __future__ import annotations

import json
import math

import bpy
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import world_cases
from helpers.gpu_probe import world_on_gpu
from helpers.paths import TESTS
from helpers.renders import render_to_exr

from shaderdemo_addon.effects import world as world_effect
from shaderdemo_addon.render import renderer
from shaderdemo_addon.scene import world_maps, world_nodes

EEVEE_IMAGES = np.load(TESTS / "data" / "eevee_world_light.npz")
EEVEE_NUMBERS = json.loads((TESTS / "data" / "eevee_world_light.json").read_text())
# Over the sphere (its edge left out), of the mean colour: the Sky within 3 % (measured 1.9 %); the
# HDRI within 12 % (measured 5.4-11.7 %): EEVEE loses light of this HDRI, ours is within 2-3 % of
# Cycles there and EEVEE 5-9 % below it (docs/benchmarks.md, "The World as light against EEVEE").
MEAN_TOLERANCE = {"sky": 0.03, "hdri": 0.12, "hdri_rotated": 0.12}


@pytest.fixture
def sphere(scene):
    world_cases.sphere_scene(scene)
    yield scene
    scene.world = None


def sphere_normals() -> tuple[np.ndarray, np.ndarray]:
    """(mask, normals on it) of the orthographic sphere view, row 0 at the top."""
    size = world_cases.SIZE
    centres = ((np.arange(size) + 0.5) / size * 2.0 - 1.0) * world_cases.SCALE / 2.0
    x, z = np.meshgrid(centres, -centres)
    mask = world_cases.sphere_mask()
    normals = np.stack([x, -np.sqrt(np.clip(1.0 - x * x - z * z, 0.0, 1.0)), z], axis=-1)
    return mask, normals[mask]


def world_light(addon):
    return addon.last_frame_stats()["world_light"]


def cached_maps(world):
    """The WorldLight the renderer made of `world` (effects/world WorldCache)."""
    return renderer.get_renderer().effect_caches["world"].entries[world_nodes.world_source(world).key]


@pytest.mark.parametrize("case", world_cases.CASES)
def test_f12_within_eevee(sphere, addon, tmp_path, case):
    if case == "sky" and bpy.app.version < (5, 0, 0):
        pytest.skip("EEVEE's numbers are of 5.0's default Sky (Multiple Scattering); 4.2 and 4.5 default to "
                    "Nishita: run benchmarks/eevee_world_light.py there for theirs")
    if case != "sky" and bpy.app.version < (4, 5, 0):
        pytest.skip("EEVEE's numbers are of 5.0.1's studio HDRI forest.exr: 4.2 ships another file of that name "
                    "(its md5 differs; ours is 23-27 % below on it): run benchmarks/eevee_world_light.py there for 4.2's")
    sphere.world = world_cases.case_world(case)
    image = render_to_exr(sphere, tmp_path / "world.exr", as_active=True)
    assert np.all(np.isfinite(image))
    errors = world_cases.sphere_errors(image, EEVEE_IMAGES[case], world_cases.sphere_mask())
    assert errors["mean_error"] < MEAN_TOLERANCE[case], errors
    stored = next(row for row in EEVEE_NUMBERS["cases"] if row["case"] == case)["L1"]["mean_error"]
    assert errors["mean_error"] == pytest.approx(stored, abs=0.01)  # what the benchmark measured
    assert world_light(addon)["kind"] == ("BAKE" if case == "sky" else "IMAGE")


def test_gpu_ambient_equals_the_float64_harmonics(sphere, addon):
    """The sphere's pixels: the harmonics and the extracted sun of the same World, in float64."""
    sphere.world = world_cases.environment_world(rotation_z=math.radians(30.0), strength=0.7)
    image = addon.render_image(sphere)
    cached = cached_maps(sphere.world)
    mask, normals = sphere_normals()
    expected = world_maps.diffuse_reference(cached.diffuse, normals)
    if cached.sun is not None:
        expected += np.maximum(normals @ cached.sun.direction, 0.0)[:, None] * cached.sun.irradiance / np.pi
    # the mesh's interpolated normals (96 x 48 segments) differ from the exact sphere's by < 1e-3 rad
    np.testing.assert_allclose(image[mask][:, :3], expected, rtol=5e-3, atol=2e-3)


def test_background_is_the_world_along_each_ray(sphere, addon):
    """Orthographic: every background pixel is the map along the camera's axis (+Y), as in EEVEE and
    Cycles; perspective: each pixel the map along its own ray."""
    sphere.world = world_cases.environment_world()
    image = addon.render_image(sphere)
    cached = cached_maps(sphere.world)
    source = world_nodes.world_source(sphere.world)
    world, _ = world_effect.world_map(source)
    along_axis = world_maps.sample_bilinear(world, world_maps.direction_to_uv(np.array([0.0, 1.0, 0.0])))
    np.testing.assert_allclose(image[0, 0, :3], along_axis, rtol=1e-4)
    np.testing.assert_allclose(image[-1, -1, :3], along_axis, rtol=1e-4)
    assert image[0, 0, 3] == 1.0
    camera = sphere.camera.data
    camera.type, camera.angle = "PERSP", math.radians(90.0)
    image = addon.render_image(sphere)
    size = world_cases.SIZE
    half = (np.arange(size) + 0.5) / size * 2.0 - 1.0  # 90 degrees: tan(45) = 1 at the frame's edge
    rays = np.stack([half[None, :].repeat(size, 0), np.ones((size, size)), -half[:, None].repeat(size, 1)], -1)
    expected = world_maps.sample_bilinear(world, world_maps.direction_to_uv(rays))
    corners = (slice(0, 6), slice(0, 6))
    np.testing.assert_allclose(image[corners][..., :3], expected[corners], rtol=2e-3, atol=1e-4)
    assert cached is not None


def test_maps_are_cached_and_follow_the_world(sphere, addon):
    sphere.world = world_cases.environment_world()
    addon.render_image(sphere)
    assert world_light(addon)["built"]
    addon.render_image(sphere)
    assert not world_light(addon)["built"]  # the next frame: from the cache
    sphere.world.node_tree.nodes["Background"].inputs["Strength"].default_value = 2.0
    addon.render_image(sphere)
    assert world_light(addon)["built"]  # a changed World: made again


def test_transparent_film_has_no_background(sphere, addon):
    sphere.world = world_cases.environment_world()
    sphere.render.film_transparent = True
    image = addon.render_image(sphere)
    assert image[0, 0, 3] == 0.0 and np.all(image[0, 0, :3] == 0.0)
    assert "world_background" not in addon.last_frame_stats()["passes"]
    mask, _ = sphere_normals()
    assert np.all(image[mask][:, 3] == 1.0) and image[mask][:, :3].mean() > 0.5  # still lit


def test_uniform_world_makes_no_maps(sphere, addon):
    world = world_cases.new_world("Uniform")
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.2, 0.3, 0.4, 1.0)
    sphere.world = world
    image = addon.render_image(sphere)
    stats = addon.last_frame_stats()
    assert stats["world_light"] is None and "world_background" not in stats["passes"]
    mask, _ = sphere_normals()
    np.testing.assert_allclose(image[mask][:, :3], np.broadcast_to((0.2, 0.3, 0.4), (mask.sum(), 3)), atol=1e-6)


def synthetic_image(name: str, values) -> bpy.types.Image:
    image = bpy.data.images.new(name, 8, 4, float_buffer=True)
    pixels = np.ones((4, 8, 4), np.float32)
    pixels[..., :3] = values
    image.pixels.foreach_set(pixels.ravel())
    return image


@pytest.mark.parametrize("kind", ["black", "strength0", "nan_inf_huge", "missing", "no_nodes"])
def test_hard_worlds(sphere, addon, kind):
    """No NaN or Inf leaves a shader; a missing image is magenta, as Blender draws it, and warned."""
    if kind == "no_nodes":
        world = world_cases.new_world("Empty")
        world.node_tree.nodes.clear()
    elif kind == "missing":
        image = bpy.data.images.new("MissingWorld", 4, 4)
        image.source, image.filepath = "FILE", str(TESTS / "data" / "no_such_world.exr")  # as a moved file
        world = world_cases.environment_world("Missing", image=image)
    else:
        values = {"black": 0.0, "strength0": 5.0,
                  "nan_inf_huge": np.array([np.nan, np.inf, 3.0e38], np.float32)}[kind]
        world = world_cases.environment_world(kind, image=synthetic_image(kind, values),
                                              strength=0.0 if kind == "strength0" else 1.0)
    sphere.world = world
    image = addon.render_image(sphere)
    stats = addon.last_frame_stats()
    assert np.all(np.isfinite(image))
    mask, _ = sphere_normals()
    if kind in {"black", "strength0", "no_nodes"}:
        assert np.all(image[..., :3] == 0.0)
    elif kind == "missing":
        np.testing.assert_allclose(image[mask][:, :3].mean(axis=0), (1.0, 0.0, 1.0), atol=1e-3)
        assert any("could not be loaded" in w and "magenta" in w for w in stats["warnings"])
    else:
        assert image[..., :3].max() <= world_maps.MAX_RADIANCE * 10


def test_harmonics_against_analytic_integrals():
    """A radiance of 1 + 0.5 z + 0.3 x: projected and convolved exactly (L1), E / pi = 1 + (0.5 z +
    0.3 x) x 2/3; the basis' band-2 pattern 3z^2 - 1 goes through the L2 cosine factor 1/4."""
    width = 512
    directions = world_maps.texel_directions(width, width // 2)
    linear = 1.0 + 0.5 * directions[..., 2] + 0.3 * directions[..., 0]
    world = np.repeat(linear[..., None], 3, axis=-1)
    normals = np.array([[0.0, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.6, 0.0, -0.8]])
    got = world_maps.diffuse_reference(world_maps.diffuse_coefficients(world_maps.project_sh(world), 1), normals)
    expected = 1.0 + (0.5 * normals[:, 2] + 0.3 * normals[:, 0]) * 2.0 / 3.0
    np.testing.assert_allclose(got[:, 0], expected, rtol=1e-4)
    quadratic = np.repeat((3.0 * directions[..., 2] ** 2 - 1.0)[..., None], 3, axis=-1) + 1.0
    got = world_maps.diffuse_reference(world_maps.diffuse_coefficients(world_maps.project_sh(quadratic), 2), normals)
    np.testing.assert_allclose(got[:, 0], 1.0 + (3.0 * normals[:, 2] ** 2 - 1.0) / 4.0, rtol=1e-4, atol=1e-4)
    assert np.isclose(world_maps.texel_solid_angles(width, width // 2).sum() * width, 4.0 * np.pi)


def test_sun_extraction_keeps_the_energy():
    width = 256
    world = np.full((width // 2, width, 3), 0.5)
    world[100, 40] = 5000.0
    clamped, sun = world_maps.extract_sun(world, 10.0)
    omega = world_maps.texel_solid_angles(width, width // 2)[..., None]
    total = (world * omega).sum(axis=(0, 1))
    np.testing.assert_allclose((clamped * omega).sum(axis=(0, 1)) + sun.irradiance, total)
    np.testing.assert_allclose(sun.direction, world_maps.texel_directions(width, width // 2)[100, 40], atol=1e-9)
    assert world_maps.extract_sun(world, 0.0)[1] is None  # Sun Threshold 0: no sun, as EEVEE


def test_radiance_levels_reference():
    """A uniform World is that colour at every roughness; a bright spot spreads as roughness grows."""
    uniform = np.full((128, 256, 3), 0.25)
    atlas = world_maps.radiance_atlas(uniform)
    directions = world_maps.texel_directions(16, 8).reshape(-1, 3)
    for roughness in (0.0, 0.1, 0.5, 0.93, 1.0, float("nan")):
        got = world_maps.radiance_reference(atlas, directions, np.nan_to_num(roughness))
        np.testing.assert_allclose(got, 0.25, rtol=1e-5)
    spot = np.zeros((128, 256, 3))
    spot[60:68, 124:132] = 100.0
    atlas = world_maps.radiance_atlas(spot)
    at_spot = world_maps.texel_directions(256, 128)[64, 128]
    sharp, rough = (world_maps.radiance_reference(atlas, at_spot, r)[0] for r in (0.0, 1.0))
    assert sharp > 10.0 * rough > 0.0


def test_world_radiance_and_ambient_on_the_gpu(sphere, addon):
    """world_radiance() (the specular lookup other shading calls) and world_ambient() on the GPU
    against their float64 mirrors, over random directions and roughness and the hard inputs: zero,
    NaN and infinite directions, roughness below 0, above 1 and NaN."""
    sphere.world = world_cases.environment_world(rotation_z=math.radians(-40.0))
    addon.render_image(sphere)
    world = cached_maps(sphere.world)
    rng = np.random.default_rng(7)
    directions = rng.normal(size=(2000, 3))
    roughness = rng.uniform(0.0, 1.0, size=(2000, 1))
    hard = np.array([[0.0, 0.0, 0.0, 0.5], [np.nan, 0.0, 1.0, 0.3], [np.inf, 1.0, 0.0, 0.2],
                     [0.0, 0.0, -1.0, -3.0], [1.0, 0.0, 0.0, 7.0], [0.0, 1.0, 0.0, np.nan], [0.0, 0.0, 1.0, 0.0]])
    rays = np.concatenate([np.concatenate([directions, roughness], axis=1), hard])
    normals = np.concatenate([directions / np.linalg.norm(directions, axis=1, keepdims=True),
                              np.tile([0.0, 0.0, 1.0], (len(hard), 1))])
    radiance, ambient = world_on_gpu(rays, normals, world)
    assert np.all(np.isfinite(radiance)) and np.all(np.isfinite(ambient))
    expected = world_maps.radiance_reference(world.atlas, rays[:, :3], rays[:, 3])
    np.testing.assert_allclose(radiance, expected, rtol=2e-3, atol=2e-4)
    expected = world_maps.diffuse_reference(world.diffuse, normals)
    if world.sun is not None:
        expected += np.maximum(normals @ world.sun.direction, 0.0)[:, None] * world.sun.irradiance / np.pi
    np.testing.assert_allclose(ambient, expected, rtol=1e-4, atol=1e-5)


HOSTILE = [math.nan, math.inf, -math.inf, 0.0, -1.0, 1e-30, 1e30, -1e30, 3.4e38, 0.5, 2.0]


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
@given(strength=st.sampled_from(HOSTILE), threshold=st.sampled_from(HOSTILE), pixel=st.sampled_from(HOSTILE),
       location=st.sampled_from(HOSTILE), rotation=st.sampled_from(HOSTILE), scale=st.sampled_from(HOSTILE),
       vector_type=st.sampled_from(["POINT", "TEXTURE", "VECTOR", "NORMAL"]))
def test_world_values_fuzz(sphere, addon, strength, threshold, pixel, location, rotation, scale, vector_type):
    """Hostile World values written through RNA (which lets NaN through): every pixel finite, and a
    Strength, Sun Threshold or Mapping value we cannot use named in the warnings."""
    world = world_cases.environment_world("Fuzz", rotation_z=0.5, image=synthetic_image("FuzzImage", pixel))
    mapping = next(n for n in world.node_tree.nodes if n.type == "MAPPING")
    mapping.inputs["Location"].default_value = (location, 0.0, 0.0)
    mapping.inputs["Rotation"].default_value = (0.0, rotation, 0.5)
    mapping.inputs["Scale"].default_value = (1.0, scale, 1.0)
    mapping.vector_type = vector_type  # Vector and Normal do not use the Location
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = strength
    world.sun_threshold = threshold
    sphere.world = world
    sphere.render.resolution_x = sphere.render.resolution_y = 16
    image = addon.render_image(sphere)
    assert np.all(np.isfinite(image))
    warnings = " ".join(addon.last_frame_stats()["warnings"])
    read = world.node_tree.nodes["Background"].inputs["Strength"].default_value
    if not (math.isfinite(read) and 0.0 <= read <= 1e6):
        assert "Background Strength" in warnings
    used = [s.default_value for s in mapping.inputs if s.identifier != "Vector" and s.enabled]
    if not all(math.isfinite(v) for value in used for v in value):
        assert "Mapping" in warnings
    if not (math.isfinite(world.sun_threshold) and world.sun_threshold >= 0.0):
        assert "sun_threshold" in warnings


def test_uniform_world_radiance_is_its_colour(addon):
    """world_radiance() under a uniform World (WorldCache.radiance_texture of no maps): its colour at
    every direction and roughness, for shading that calls it whatever the World."""
    from types import SimpleNamespace

    cache = renderer.get_renderer().effect_caches["world"]
    texture = cache.radiance_texture(None, (0.2, 0.3, 0.4))
    assert cache.radiance_texture(None, (0.2, 0.3, 0.4)) is texture  # made once per colour
    uniform = SimpleNamespace(radiance=texture, diffuse=np.zeros((9, 3)), sun=None)
    rng = np.random.default_rng(3)
    rays = np.concatenate([rng.normal(size=(300, 3)), rng.uniform(-0.5, 1.5, size=(300, 1))], axis=1)
    radiance, _ = world_on_gpu(rays, np.tile([0.0, 0.0, 1.0], (300, 1)), uniform)
    np.testing.assert_allclose(radiance, np.broadcast_to((0.2, 0.3, 0.4), radiance.shape), rtol=1e-6)


def test_a_principled_metal_reflects_the_worlds_light_and_says_it_is_blurred(sphere, addon):
    """A mirror-like metal under the HDRI: its reflection is the World's harmonics along the reflected
    ray (Principled's world_specular_light), so each pixel follows the World, not one colour; the
    blurred reflection is named. Under a uniform World the same metal is that colour x its reflectance."""
    from shaderdemo_addon.effects.lit import WORLD_REFLECTION

    principled = sphere.objects["WorldSphere"].data.materials[0].node_tree.nodes["Principled BSDF"]
    principled.inputs["Metallic"].default_value = 1.0
    principled.inputs["Roughness"].default_value = 0.3
    sphere.world = world_cases.environment_world(rotation_z=math.radians(30.0))
    image = addon.render_image(sphere)[..., :3]
    mask, normals = sphere_normals()
    cached = cached_maps(sphere.world)
    view = np.array([0.0, 1.0, 0.0])  # from the camera at -Y into the scene
    reflected = view - 2.0 * (normals @ view)[:, None] * normals
    lit = world_maps.diffuse_reference(cached.diffuse, reflected)
    lit_enough = lit.mean(axis=1) > 0.05  # not where the harmonics reach 0 (the dark ground below the horizon)
    ratio = image[mask].mean(axis=1)[lit_enough] / lit.mean(axis=1)[lit_enough]
    assert np.isfinite(image).all()
    assert np.std(image[mask].mean(axis=1)) > 0.02  # the World's light varies over the sphere
    assert np.std(ratio) < 0.25 * np.mean(ratio)  # and the metal follows it along the reflected rays
    assert WORLD_REFLECTION in addon.last_frame_stats()["warnings"]
