"""The screen-space outline by distance field (jump flood): width against an exact Euclidean
distance transform at 8, 32 and 128 px, anti-aliased edge, per-object colour and width, inner
lines kept, bad widths clamped with a warning."""

from __future__ import annotations

import math

import numpy as np
import pytest
from helpers.scenes import ortho_camera, sphere, sun

from shaderdemo_addon.effects.edge_outline import flood_steps, silhouette_distance

MAGENTA = (1.0, 0.0, 1.0)
BLUE_BACKGROUND = (0.0, 0.0, 1.0, 1.0)
SIZE = 160


def outlined_sphere(scene, width, name="Ball", radius=0.5, color=MAGENTA):
    ob = sphere(scene, name=name, radius=radius, segments=48, rings=24, color=(1.0, 1.0, 1.0, 1.0))
    ob.shaderdemo.outline.enabled, ob.shaderdemo.outline.mode = True, "SCREEN"
    ob.shaderdemo.outline.color, ob.shaderdemo.outline.width = color, width
    return ob


def silhouette_of(image) -> np.ndarray:
    return ~np.all(np.abs(image[..., :3] - BLUE_BACKGROUND[:3]) < 1e-4, axis=-1)


def render_pair(addon, scene, ob, size=SIZE):
    ob.shaderdemo.outline.enabled = False
    plain = addon.render_image(scene, size, size)
    ob.shaderdemo.outline.enabled = True
    return plain, addon.render_image(scene, size, size)


@pytest.mark.parametrize("width, size, where, radius", [(8.0, 128, (0.0, 0.0), 0.5), (32.0, 160, (0.0, 0.0), 0.5),
                                                         (128.0, 200, (-1.0, -1.0), 0.3)])
def test_distance_field_outline_is_the_exact_width(addon, scene, width, size, where, radius):
    """Outside the silhouette, the outline's coverage (magenta over blue: the red channel) is >= 0.5
    exactly where the exact distance is <= the width, at every pixel more than 1 px from the width
    (in fact everywhere), and it equals clamp(width + 0.5 - distance) in the anti-aliased band."""
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ortho_camera(scene, 3.0)
    sun(scene, "Key", (1, 1, 1), (0.5, 0.3, 1.0), 0.8)
    ob = outlined_sphere(scene, width, radius=radius)
    ob.location = (*where, 0.0)  # (the 128 px ring in a corner: its edge inside the frame)
    plain, image = render_pair(addon, scene, ob, size)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects", "outline_flood", "outline_edges"]
    assert stats["draw_calls"] == 1 + 1 + len(flood_steps(width)) + 1  # surface, seeds, flood steps, composite
    silhouette = silhouette_of(plain)
    distance = silhouette_distance(silhouette)
    outside = ~silhouette
    coverage = image[..., 0]
    assert np.isfinite(image).all()
    sure = outside & (np.abs(distance - width) > 1.0)
    wrong = sure & ((coverage >= 0.5) != (distance <= width))
    assert sure.sum() > 0.5 * outside.sum() and not wrong.any(), (width, int(wrong.sum()))
    band = outside & (np.abs(distance - width) < 0.5)
    expected = np.clip(width + 0.5 - distance, 0.0, 1.0)
    assert band.sum() > 20
    assert np.mean(np.abs(coverage[band] - expected[band]) < 0.01) > 0.98  # one pixel of coverage
    inside_outline = outside & (distance <= width - 0.5)
    assert np.all(np.abs(image[inside_outline][:, :3] - MAGENTA) < 1e-4)
    assert np.array_equal(image[silhouette], plain[silhouette])  # a sphere: no inner line on it


def test_each_object_keeps_its_colour_and_width(addon, scene):
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ortho_camera(scene, 4.0)
    left = outlined_sphere(scene, 6.0, "Left", radius=0.5, color=(1.0, 0.0, 0.0))
    right = outlined_sphere(scene, 20.0, "Right", radius=0.5, color=(0.0, 1.0, 0.0))
    left.location, right.location = (-1.0, 0.0, 0.0), (1.0, 0.0, 0.0)
    image = addon.render_image(scene, SIZE, SIZE)
    row = image[SIZE // 2]
    red = np.nonzero(row[:, 0] > 0.49)[0]  # coverage 0.5 at the width exactly
    green = np.nonzero(row[:, 1] > 0.49)[0]
    # the left sphere spans 20..59 px on this row, the right one 100..139: a run of its width each side
    assert np.sum(red < 20) == 6 and np.sum((red >= 60) & (red < 80)) == 6, red
    assert np.sum(green >= 140) == 20 and np.sum((green < 100) & (green >= 80)) == 20, green


def test_inner_lines_where_two_outlined_objects_overlap(addon, scene):
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ortho_camera(scene, 3.0)
    back = outlined_sphere(scene, 4.0, "Back", radius=0.8)
    front = outlined_sphere(scene, 4.0, "Front", radius=0.4)
    back.location, front.location = (0.0, 0.0, 0.0), (0.3, 0.0, 1.0)
    image = addon.render_image(scene, 96, 96)
    magenta = np.all(np.abs(image[..., :3] - MAGENTA) < 1e-3, axis=-1)
    back.shaderdemo.outline.enabled = front.shaderdemo.outline.enabled = False
    silhouette = silhouette_of(addon.render_image(scene, 96, 96))
    assert (magenta & silhouette).sum() > 30  # the front ball's rim over the back ball


@pytest.mark.parametrize("value, used", [(0.0, 1.0), (-5.0, 1.0), (math.nan, 1.0), (1.0e9, 256.0), (300.0, 256.0)])
def test_bad_pixel_widths_are_clamped_with_a_warning(addon, scene, value, used):
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ortho_camera(scene, 3.0)
    ob = outlined_sphere(scene, 4.0)
    ob.shaderdemo.outline["width"] = value  # an ID property: past Blender's limits
    image = addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    said = "256 used" if used == 256.0 else "used"  # 0, negative, NaN: the field's rule (then 1 px)
    assert any("outline.width" in w and said in w for w in stats["warnings"]), stats["warnings"]
    assert stats["draw_calls"] == 3 + len(flood_steps(used))


def test_flood_steps_reach_the_width():
    for width in (1.0, 2.0, 3.0, 8.0, 100.0, 256.0):
        steps = flood_steps(width)
        assert steps[-2:] == [1, 1] and sum(steps) - 1 >= width and steps[0] < 2 * width + 1
    assert len(flood_steps(256.0)) == 10


def test_exact_distance_reference():
    mask = np.zeros((9, 11), bool)
    mask[4, 5] = True
    y, x = np.mgrid[:9, :11]
    assert np.allclose(silhouette_distance(mask), np.hypot(y - 4, x - 5))
    mask[2:7, 3:9] = True
    distance = silhouette_distance(mask)
    assert distance[0, 0] == pytest.approx(math.hypot(2, 3)) and distance[4, 10] == 2.0 and distance[4, 5] == 0.0
