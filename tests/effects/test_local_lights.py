"""Spot and point lights: GPU against the float64 reference, hard cases, widgets."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers.local_lights import expected_light, local_light
from helpers.scenes import link, material, ortho_camera, ortho_pixel_centres, sun

from shaderdemo_addon.effects.lit import shade_reference

SIZE = 96
SCALE = 8.0
AMBIENT = 0.2
# float32 shading of the same equation: differences are rounding (~1e-6) except where the cone
# mask is steep; 2e-3 covers a blend band a few pixels wide.
TOLERANCE = 2e-3


def floor(scene, size=SCALE):
    """A white square at z = 0 facing +Z, covering the whole orthographic view."""
    mesh = bpy.data.meshes.new("Floor")
    half = size / 2
    mesh.from_pydata([(-half, -half, 0), (half, -half, 0), (half, half, 0), (-half, half, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material("FloorWhite", (1.0, 1.0, 1.0, 1.0)))
    return link(scene, "Floor", mesh)


def floor_reference(lights, suns=(), saturate=True):
    x, y = ortho_pixel_centres(SIZE, SIZE, SCALE)
    positions = np.stack([x, y, np.zeros_like(x)], axis=-1)
    normals = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)
    view = np.broadcast_to([0.0, 0.0, 1.0], positions.shape)  # orthographic camera looking down -Z
    return shade_reference(normals, np.ones(3), suns, [AMBIENT] * 3, saturate, positions, lights, view)


def render_floor(addon, scene):
    ortho_camera(scene, SCALE)
    floor(scene)
    return addon.render_image(scene, SIZE, SIZE)


CASES = {
    "spot_original": dict(),
    "spot_specular": dict(specular=0.8),
    "spot_inverse_square_range": dict(falloff="INVERSE_SQUARE", distance=5.0, power=2000.0),
    "spot_inverse_square": dict(falloff="INVERSE_SQUARE", power=2000.0, blend=1.0),
    "spot_wide_180": dict(size_degrees=180.0, blend=0.5, distance=6.0),
    "spot_narrow": dict(size_degrees=8.0, blend=0.5, location=(0.0, 0.0, 3.0), aim_at=(0.0, 0.0, 0.0)),
    "point_original": dict(kind="POINT", distance=4.0, location=(1.0, -0.5, 1.5)),
    "point_inverse_square": dict(kind="POINT", falloff="INVERSE_SQUARE", power=500.0, specular=0.5),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_local_light_matches_reference(addon, scene, case):
    ob = local_light(scene, **CASES[case])
    image = render_floor(addon, scene)
    expected = floor_reference([expected_light(ob)])
    error = np.abs(image[..., :3] - expected)
    assert error.max() < TOLERANCE, f"{case}: max error {error.max():.2e}"
    assert addon.last_frame_stats()["local_lights"] == 1
    assert image[..., :3].max() > AMBIENT + 0.1  # the light reached the floor


def test_hard_edge_matches_reference_away_from_the_edge(addon, scene):
    ob = local_light(scene, blend=0.0, size_degrees=40.0)
    image = render_floor(addon, scene)
    light = expected_light(ob)
    expected = floor_reference([light])
    x, y = ortho_pixel_centres(SIZE, SIZE, SCALE)
    to_point = np.stack([x, y, np.zeros_like(x)], axis=-1) - light.position
    cos = (to_point @ light.axis) / np.linalg.norm(to_point, axis=-1)
    near_edge = np.abs(cos - math.cos(math.radians(20.0))) < 2e-3
    assert 0 < near_edge.sum() < 0.1 * SIZE * SIZE
    assert np.abs(image[..., :3] - expected)[~near_edge].max() < TOLERANCE
    inside, outside = cos > math.cos(math.radians(20.0)), cos < math.cos(math.radians(20.0))
    assert np.allclose(image[..., 0][outside & ~near_edge], AMBIENT, atol=1e-6)  # outside: ambient only
    assert image[..., 0][inside & ~near_edge].min() > AMBIENT + 0.05


def test_light_below_the_surface_lights_nothing(addon, scene):
    """Per-pixel light vector: a light the surface does not face adds nothing (the original's
    use of the spot axis for N.L lit such surfaces)."""
    local_light(scene, kind="POINT", location=(0.0, 0.0, -1.0), power=5000.0)
    image = render_floor(addon, scene)
    assert np.allclose(image[..., :3], AMBIENT, atol=1e-6)


HARD_CASES = {
    "surface_at_the_light": dict(kind="POINT", location=(SCALE / SIZE / 2, SCALE / SIZE / 2, 0.0),
                                 falloff="INVERSE_SQUARE"),
    "spot_at_the_surface": dict(location=(SCALE / SIZE / 2, -SCALE / SIZE / 2, 0.0), aim_at=(1.0, 0.0, -1.0)),
    "target_at_the_light": dict(location=(0.0, 0.0, 2.0), aim_at=(0.0, 0.0, 2.0)),
    "size_1_degree": dict(size_degrees=1.0, blend=0.5, location=(SCALE / SIZE / 2, SCALE / SIZE / 2, 3.0),
                          aim_at=(SCALE / SIZE / 2, SCALE / SIZE / 2, 0.0)),
    "size_1_degree_hard": dict(size_degrees=1.0, blend=0.0, location=(SCALE / SIZE / 2, SCALE / SIZE / 2, 3.0),
                               aim_at=(SCALE / SIZE / 2, SCALE / SIZE / 2, 0.0)),
    "size_180_blend_1": dict(size_degrees=180.0, blend=1.0),
    "blend_0": dict(blend=0.0),
    "range_0": dict(distance=0.0),
    "range_0_inverse_square": dict(distance=0.0, falloff="INVERSE_SQUARE"),
    "range_shorter_than_distance": dict(distance=1.0),
    "huge_power": dict(power=1e30, falloff="INVERSE_SQUARE", specular=1.0),
    "tiny_power": dict(power=1e-30),
    "negative_power": dict(power=-500.0),
    "far_away": dict(location=(1e5, 0.0, 1e5), aim_at=(0.0, 0.0, 0.0), size_degrees=10.0, power=1e12,
                     falloff="INVERSE_SQUARE"),
}


@pytest.mark.parametrize("case", sorted(HARD_CASES))
def test_hard_cases_stay_finite_and_in_range(addon, scene, case):
    ob = local_light(scene, **HARD_CASES[case])
    if case == "target_at_the_light":
        target = link(scene, "Target", None)
        target.location = ob.location
        track = ob.constraints.new("TRACK_TO")
        track.target = target
    image = render_floor(addon, scene)
    assert np.isfinite(image).all()
    assert image.min() >= 0.0 and image[..., :3].max() <= 1.0
    if case in {"range_0", "range_0_inverse_square", "range_shorter_than_distance", "tiny_power",
                "negative_power"}:
        # the exact answer is known: no light reaches the floor, so ambient only
        assert np.allclose(image[..., :3], AMBIENT, atol=1e-6)
    if case.startswith("size_1_degree"):
        lit = image[..., 0] > AMBIENT + 1e-3
        assert lit.sum() == 1 and lit[SIZE // 2 - 1, SIZE // 2]  # a 0.05 m spot lights one pixel


def test_output_is_continuous_in_cone_size_blend_and_range(addon, scene):
    """Shrinking a parameter step shrinks the change of the image in proportion (no jumps)."""
    ob = local_light(scene, size_degrees=40.0, blend=0.3, location=(0.0, 0.0, 3.0), aim_at=(0.0, 0.0, 0.0),
                     distance=4.0)
    ortho_camera(scene, SCALE)
    floor(scene)

    def change(attribute, value, step):
        setattr(ob.data, attribute, value)
        base = addon.render_image(scene, 48, 48)
        setattr(ob.data, attribute, value + step)
        return np.abs(addon.render_image(scene, 48, 48) - base).max()

    for attribute, value, step in (("spot_size", math.radians(40.0), math.radians(0.4)),
                                   ("spot_blend", 0.3, 0.02), ("cutoff_distance", 4.0, 0.05)):
        big, small = change(attribute, value, step), change(attribute, value, step / 4)
        assert 0 < big < 0.5 and small < 0.4 * big, (attribute, big, small)
    images = []
    for blend in (1e-3, 1e-4, 0.0):  # a shrinking blend band converges to the hard edge
        ob.data.spot_blend = blend
        images.append(addon.render_image(scene, 48, 48))
    assert np.mean(np.abs(images[1] - images[2]) > 1e-3) < 0.01


def test_suns_only_scene_runs_no_local_light_work(addon, scene):
    ortho_camera(scene, SCALE)
    floor(scene)
    sun(scene, "Key", (1, 1, 1), (0, 0, 1), 0.5)
    image = addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["local_lights"] == 0
    assert np.allclose(image[..., :3], 0.7, atol=1e-6)


def test_widget_in_render_only_when_asked_and_touches_no_lit_pixel(addon, scene):
    ortho_camera(scene, SCALE, location=(0.0, 0.0, 10.0))
    floor(scene)
    local_light(scene, location=(-1.0, 0.5, 3.0), aim_at=(1.0, -0.5, 0.0), distance=6.0)
    sun(scene, "Key", (1, 1, 1), (0.2, 0.1, 1.0), 0.2).location = (2.5, 2.5, 1.0)
    plain = addon.render_image(scene, SIZE, SIZE)
    assert "light_widgets" not in addon.last_frame_stats()["passes"]
    scene.shaderdemo.widgets.in_render = True
    with_widgets = addon.render_image(scene, SIZE, SIZE)
    assert addon.last_frame_stats()["passes"] == ["lit_objects", "light_widgets"]
    changed = np.any(np.abs(with_widgets - plain) > 1e-6, axis=-1)
    assert 0.005 < changed.mean() < 0.2  # thin lines, not a fill
    assert np.array_equal(with_widgets[~changed], plain[~changed])  # every other pixel untouched
    # the aim line runs from the light towards its target: pixels near both ends changed
    px = lambda x, y: (int((SCALE / 2 - y) / SCALE * SIZE), int((x + SCALE / 2) / SCALE * SIZE))  # noqa: E731
    for x, y in ((-1.0, 0.5), (1.0, -0.5)):
        r, c = px(x, y)
        assert changed[max(r - 2, 0):r + 3, max(c - 2, 0):c + 3].any()
    scene.shaderdemo.widgets.in_render = False
    assert np.array_equal(addon.render_image(scene, SIZE, SIZE), plain)
