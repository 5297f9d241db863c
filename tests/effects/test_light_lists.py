"""Per-object light lists (scene/light_reach.py): a spot or point light whose range or cone misses an
object is not in its loop (the stats' local_light_pairs and the variant's light count say so), and the
image stays the float64 reference's with every light (exact for a Custom Distance and a cone; beyond the
Light Threshold, less than the threshold is dropped)."""

from __future__ import annotations

from dataclasses import replace
from types import SimpleNamespace

import bpy
import numpy as np
import pytest
from helpers.local_lights import expected_light, local_light
from helpers.renders import render_to_exr
from helpers.scenes import link, material, ortho_camera, ortho_pixel_centres

from shaderdemo_addon.effects.lit import shade_reference
from shaderdemo_addon.scene import light_reach
from shaderdemo_addon.scene.lights import LocalLight
from shaderdemo_addon.scene.snapshot import DrawObject, normal_matrix

SIZE = 64
SCALE = 8.0
AMBIENT = 0.2
TOLERANCE = 2e-3  # float32 shading of the reference's equation (tests/effects/test_local_lights.py)


def two_tiles(scene):
    """White squares x in [-4, 0] and [0, 4] (y in [-4, 4]) at z = 0, filling the orthographic view."""
    ortho_camera(scene, SCALE)
    for name, x0 in (("Left", -4.0), ("Right", 0.0)):
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata([(x0, -4, 0), (x0 + 4, -4, 0), (x0 + 4, 4, 0), (x0, 4, 0)], [], [(0, 1, 2, 3)])
        mesh.materials.append(material(f"{name}White", (1.0, 1.0, 1.0, 1.0)))
        link(scene, name, mesh)


def reference(lights) -> np.ndarray:
    x, y = ortho_pixel_centres(SIZE, SIZE, SCALE)
    positions = np.stack([x, y, np.zeros_like(x)], axis=-1)
    up = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)
    return shade_reference(up, np.ones(3), (), [AMBIENT] * 3, True, positions, lights, up)


def left_half() -> np.ndarray:
    x, _ = ortho_pixel_centres(SIZE, SIZE, SCALE)
    return x < 0.0


def test_a_light_beyond_its_custom_distance_is_not_in_the_objects_loop(addon, scene, tmp_path, fresh_shaders):
    """F12: each tile's point light ends (Custom Distance 2.5 m) before the other tile."""
    two_tiles(scene)
    lights = [local_light(scene, kind="POINT", location=(x, 0.0, 1.0), distance=2.5, power=300.0) for x in (-2.5, 2.5)]
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    image = render_to_exr(scene, tmp_path / "tiles.exr")
    stats = addon.last_frame_stats()
    assert stats["local_lights"] == 2 and stats["local_light_pairs"] == [2, 4]  # each tile shades one light
    compiled = [name for name in stats["shaders_compiled"] if name.startswith("lit[")]
    assert compiled and all("local=1," in name for name in compiled)  # a loop of one light, not two
    # the left tile's light is the frame's first (a constant index), the right's is read from its list
    assert sorted("light_list" in name for name in compiled) == [False, True]
    scene.view_layers[0].update()  # the lights' matrix_world (the operator evaluated its own depsgraph)
    expected = reference([expected_light(ob) for ob in lights])
    assert np.abs(image[..., :3] - expected).max() < TOLERANCE
    assert image[..., 0][left_half()].max() > AMBIENT + 0.1 and image[..., 0][~left_half()].max() > AMBIENT + 0.1


def test_a_spot_whose_cone_misses_an_object_is_not_in_its_loop(addon, scene):
    two_tiles(scene)
    spot = local_light(scene, location=(-2.0, 0.0, 3.0), aim_at=(-2.0, 0.0, 0.0), size_degrees=40.0, blend=0.5)
    image = addon.render_image(scene, SIZE, SIZE)
    assert addon.last_frame_stats()["local_light_pairs"] == [1, 2]
    scene.view_layers[0].update()
    assert np.abs(image[..., :3] - reference([expected_light(spot)])).max() < TOLERANCE
    assert image[..., 0].max() > AMBIENT + 0.1


def test_an_inverse_square_light_ends_at_the_light_threshold(addon, scene):
    """2.4 W: its brightest channel falls to 0.01 at 2.47 m, before the right tile (2.69 m away), which
    then draws less than 0.01 less than the reference there; Light Threshold 0 keeps it everywhere."""
    two_tiles(scene)
    ob = local_light(scene, kind="POINT", location=(-2.5, 0.0, 1.0), power=2.4, falloff="INVERSE_SQUARE")
    scene.view_layers[0].update()
    light = expected_light(ob)
    assert scene.eevee.light_threshold == pytest.approx(0.01)  # Blender's default
    image = addon.render_image(scene, SIZE, SIZE)[..., :3]
    assert addon.last_frame_stats()["local_light_pairs"] == [1, 2]
    full, unlit = reference([light]), reference([])
    left = left_half()
    assert np.abs(image - full)[left].max() < TOLERANCE and np.abs(image - unlit)[~left].max() < TOLERANCE
    dropped = (full - unlit)[~left]
    assert 0.0 < dropped.max() < 0.01
    scene.eevee.light_threshold = 0.0
    image = addon.render_image(scene, SIZE, SIZE)[..., :3]
    assert addon.last_frame_stats()["local_light_pairs"] == [2, 2]
    assert np.abs(image - full).max() < TOLERANCE


def random_light(rng, index: int) -> LocalLight:
    spot = rng.random() < 0.6
    half = rng.uniform(0.01, np.pi / 2) if spot else np.pi
    axis = rng.normal(size=3)
    falloff = "INVERSE_SQUARE" if rng.random() < 0.5 else "ORIGINAL"
    distance = rng.uniform(0.0, 6.0) if rng.random() < 0.6 else -1.0
    return LocalLight(name=f"L{index}", kind="SPOT" if spot else "POINT", position=rng.uniform(-6, 6, 3),
                      axis=axis / np.linalg.norm(axis), color=rng.uniform(0, 3, 3), radius=rng.uniform(1e-3, 0.5),
                      one_minus_cos_half=1 - np.cos(half) if spot else 3.0,
                      blend_width=(1 - np.cos(half)) * rng.choice([0.0, 0.3, 1.0]) if spot else 0.0,
                      range=distance, falloff=falloff, specular_strength=0.0, specular_hardness=1.0,
                      spot_size=2 * half if spot else 2 * np.pi)


def random_object(rng):
    """A box of a random size under a random rotation, non-uniform scale and translation (one axis may be flat)."""
    low = rng.uniform(-1, 0, 3)
    high = low + rng.uniform(0, 2, 3) * (rng.random(3) > 0.15)
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    model = np.eye(4)
    model[:3, :3] = q @ np.diag(rng.uniform(0.2, 2.0, 3))
    model[:3, 3] = rng.uniform(-6, 6, 3)
    entry = SimpleNamespace(arrays=SimpleNamespace(bounds=np.array([low, high], dtype=np.float32)))
    return DrawObject("Box", (), entry, model, normal_matrix(model), [], "LIT"), (low, high)


def test_a_light_left_out_lights_no_point_of_the_object():
    """Fuzz (float64): wherever an object's list leaves a light out, the light's radiance at its box's
    corners and at points inside is 0, or below the threshold for an inverse-square light without a distance."""
    rng = np.random.default_rng(7)
    threshold = 0.01
    lights = [random_light(rng, i) for i in range(16)]
    objects, boxes = zip(*(random_object(rng) for _ in range(60)))
    masks = light_reach.reach_mask(list(objects), lights, threshold)
    from shaderdemo_addon.effects.local_lights import local_light_at

    left_out = 0
    for ob, (low, high), mask in zip(objects, boxes, masks):
        corners = np.array([[x, y, z] for x in (low[0], high[0]) for y in (low[1], high[1]) for z in (low[2], high[2])])
        local = np.concatenate([corners, rng.uniform(low, high, (300, 3))])
        points = local @ ob.model[:3, :3].T + ob.model[:3, 3]
        for i, light in enumerate(lights):
            if (mask >> i) & 1:
                continue
            left_out += 1
            radiance = local_light_at(points, light)[1]
            bound = threshold if light.falloff == "INVERSE_SQUARE" and light.range < 0 else 0.0
            assert radiance.max() <= bound, f"light {i} ({light.kind}, range {light.range:.2f}) reaches the object"
    assert 0.2 * len(masks) * len(lights) < left_out < 0.95 * len(masks) * len(lights)


def test_objects_moving_across_the_shutter_keep_every_light():
    rng = np.random.default_rng(3)
    light = LocalLight(name="L", kind="POINT", position=np.array([100.0, 0.0, 0.0]), axis=np.array([0.0, 0.0, -1.0]),
                       color=np.ones(3), radius=0.1, one_minus_cos_half=3.0, blend_width=0.0, range=1.0,
                       falloff="ORIGINAL", specular_strength=0.0, specular_hardness=1.0)
    still, _ = random_object(rng)
    moving, _ = random_object(rng)
    moving = replace(moving, motion=object())
    out = light_reach.reach_masks([still, moving], [light], 0.01)
    assert out[0].light_masks[1] & 1 == 0 and out[1] is moving
