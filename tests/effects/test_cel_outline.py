"""Cel bands against the numpy rule, the hull outline on hard edges, pixel widths, and cost."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
import pytest
from mathutils import Euler
from helpers.scenes import cube, link, material, mesh_object, ortho_camera, ortho_pixel_centres, sphere, sun, unit

from shaderdemo_addon.effects import cel

MAGENTA = np.array([1.0, 0.0, 1.0])
BLUE_BACKGROUND = (0.0, 0.0, 1.0, 1.0)


def cel_sphere(scene, base=(0.9, 0.8, 0.7, 1.0)):
    ortho_camera(scene, 2.4)
    ob = sphere(scene, color=base)
    ob.shaderdemo.shading_model = "CEL"
    return ob


def test_bands_match_the_numpy_rule_at_sampled_pixels(addon, scene):
    cel_sphere(scene)
    key = sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 1.0)
    size = 128
    image = addon.render_image(scene, size, size)
    x, y = ortho_pixel_centres(size, size, 2.4)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1 - r2, 0, None))], axis=-1)
    intensity = np.clip(normals @ unit(np.array(key.matrix_world.to_3x3().col[2])), 0.0, 1.0)
    thresholds, factors = np.array(cel.ORIGINAL_THRESHOLDS), np.array(cel.ORIGINAL_FACTORS)
    expected = cel.cel_reference(intensity, thresholds, factors)[..., None] * [0.9, 0.8, 0.7]
    # the faceted sphere moves intensities by ~3e-3 near a threshold: compare away from the edges
    away = (r2 < 0.9**2) & (np.min(np.abs(intensity[..., None] - thresholds), axis=-1) > 0.01)
    assert away.sum() > 0.5 * (r2 < 0.81).sum()
    assert np.abs(image[..., :3][away] - expected[away]).max() < 1e-5
    assert len(np.unique(np.round(image[..., 0][r2 < 0.81], 4))) == 4  # four bands, nothing between


@pytest.mark.parametrize("strength, factor", [(0.95, 0.7), (0.5, 0.35), (0.05, 0.2), (0.9500001, 1.0),
                                              (0.5000001, 0.7), (0.0, 0.2), (1.0, 1.0)])
def test_intensity_exactly_at_a_threshold_falls_in_the_band_below(addon, scene, strength, factor):
    """`>` as in the original: 0.5 exactly is not above 0.5, so it takes the 0.35 band."""
    ortho_camera(scene, 2.0)
    mesh = bpy.data.meshes.new("Flat")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material("FlatWhite", (1.0, 1.0, 1.0, 1.0)))
    ob = link(scene, "Flat", mesh)
    ob.shaderdemo.shading_model = "CEL"
    sun(scene, "Overhead", (1, 1, 1), (0.0, 0.0, 1.0), strength)  # N.L = 1 exactly
    for soft in (False, True):  # flat: fwidth is 0, so soft edges give the same rule
        ob.shaderdemo.cel.soft_edges = soft
        image = addon.render_image(scene, 8, 8)
        assert np.all(image[..., :3] == np.float32(factor)), (strength, soft, image[4, 4])


def test_custom_bands_and_soft_edges(addon, scene):
    ob = cel_sphere(scene, base=(1.0, 1.0, 1.0, 1.0))
    settings = ob.shaderdemo
    settings.cel.band_count = 3
    settings.cel.thresholds = (0.3, 0.8, 0, 0, 0, 0, 0)  # unsorted on purpose: bands sort by threshold
    settings.cel.factors = (0.4, 0.9, 0.1, 0, 0, 0, 0, 0)
    sun(scene, "Key", (1, 1, 1), (0.0, 0.0, 1.0), 1.0)
    hard = addon.render_image(scene, 96, 96)
    inside = np.any(np.abs(hard[..., :3] - (0.1, 0.2, 0.3)) > 1e-3, axis=-1)  # not the background
    values = set(np.unique(hard[..., 0][inside]).tolist())
    assert values == {float(np.float32(v)) for v in (0.9, 0.4, 0.1)}
    settings.cel.soft_edges = True
    soft = addon.render_image(scene, 96, 96)
    between = (soft[..., 0] > 0.11) & (soft[..., 0] < 0.39) | (soft[..., 0] > 0.41) & (soft[..., 0] < 0.89)
    assert between.sum() > 0
    runs = np.diff(np.flatnonzero(np.diff(np.concatenate([[0], between[48].astype(int), [0]]))))[::2]
    assert len(runs) >= 2 and runs.max() <= 3  # each blended edge is a pixel or two wide, not a gradient
    assert np.abs(soft - hard).max() < 0.81 and np.isfinite(soft).all()


def cube_with_hull(scene, width=0.08, mode="WORLD"):
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ob = cube(scene, size=1.2, color=(1.0, 1.0, 1.0, 1.0))
    ob.shaderdemo.shading_model = "CEL"
    ob.shaderdemo.outline.enabled = True
    ob.shaderdemo.outline.color = tuple(MAGENTA)
    ob.shaderdemo.outline.width = width
    ob.shaderdemo.outline.width_mode = mode
    sun(scene, "Key", (1, 1, 1), (0.5, 0.3, 1.0), 0.8)
    return ob


def classify(image):
    outline = np.all(np.abs(image[..., :3] - MAGENTA) < 1e-3, axis=-1)
    background = np.all(np.abs(image[..., :3] - BLUE_BACKGROUND[:3]) < 1e-3, axis=-1)
    return outline, background, ~outline & ~background


@pytest.mark.parametrize("rotation", [(0.0, 0.0, 0.0), (0.5, 0.3, 0.7), (0.9, 0.0, 0.785), (0.2, 1.1, 0.4),
                                      (math.pi / 4, math.pi / 4, 0.0)])
def test_cube_outline_ring_is_closed(addon, scene, rotation):
    ortho_camera(scene, 3.0)
    ob = cube_with_hull(scene)
    ob.rotation_euler = rotation
    image = addon.render_image(scene, 96, 96)
    outline, background, surface = classify(image)
    assert addon.last_frame_stats()["passes"] == ["cel_objects", "outline_hulls"]
    assert surface.sum() > 500 and outline.sum() > 100
    padded = np.pad(background, 1)
    touches_background = padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:]
    assert not (surface & touches_background).any(), "a background pixel touches the cube: the ring has a gap"


def outline_widths(outlined, plain) -> np.ndarray:
    """Width in pixels at each pixel of the silhouette's edge: the distance from it to the nearest
    background pixel of the outlined image, less half a pixel (a gap gives 0.5 at most)."""
    outline, _, _ = classify(outlined)
    silhouette = ~np.all(np.abs(plain[..., :3] - BLUE_BACKGROUND[:3]) < 1e-3, axis=-1)
    padded = np.pad(silhouette, 1)
    inner = padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    edge_y, edge_x = np.nonzero(silhouette & ~inner)
    rows, cols = np.nonzero(silhouette | outline)
    box = (slice(max(rows.min() - 2, 0), rows.max() + 3), slice(max(cols.min() - 2, 0), cols.max() + 3))
    free = np.zeros_like(silhouette)
    free[box] = ~(silhouette | outline)[box]
    background_y, background_x = np.nonzero(free)
    return np.min(np.hypot(background_y[:, None] - edge_y[None], background_x[:, None] - edge_x[None]), axis=0) - 0.5


def hard_and_smooth_cylinder(scene):
    """Flat caps on a smooth side: creases between smooth and flat patches, as on the fandisk."""
    ob = mesh_object(scene, "Cylinder", lambda bm: bmesh.ops.create_cone(
        bm, cap_ends=True, segments=32, radius1=0.6, radius2=0.6, depth=1.4), (1.0, 1.0, 1.0, 1.0))
    for polygon in ob.data.polygons:
        polygon.use_smooth = len(polygon.vertices) == 4
    return ob


OUTLINED_MESHES = {
    "cube": lambda scene: cube(scene, size=1.4, color=(1.0, 1.0, 1.0, 1.0)),
    "hard_and_smooth": hard_and_smooth_cylinder,
    "sphere": lambda scene: sphere(scene, radius=0.8, segments=64, rings=32, color=(1.0, 1.0, 1.0, 1.0)),
}


@pytest.mark.parametrize("kind", OUTLINED_MESHES)
def test_hull_outline_is_the_width_asked_on_hard_edges_too(addon, scene, kind):
    """Mean and minimum width along the whole silhouette within 15 % of the width asked, in pixel
    and world modes, at three angles (before: a cube's faces were offset by 0.58-0.71 widths)."""
    size, asked = 128, 8.0
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    ortho_camera(scene, 3.0)
    ob = OUTLINED_MESHES[kind](scene)
    ob.shaderdemo.shading_model, ob.shaderdemo.outline.color = "CEL", tuple(MAGENTA)
    sun(scene, "Key", (1, 1, 1), (0.5, 0.3, 1.0), 0.8)
    for rotation in ((0.3, 0.2, 0.1), (0.6, 0.4, 0.9), (1.0, 0.5, 0.3)):
        ob.rotation_euler = rotation
        ob.shaderdemo.outline.enabled = False
        plain = addon.render_image(scene, size, size)
        ob.shaderdemo.outline.enabled = True
        for mode, width in (("PIXELS", asked), ("WORLD", asked * 3.0 / size)):
            ob.shaderdemo.outline.width, ob.shaderdemo.outline.width_mode = width, mode
            widths = outline_widths(addon.render_image(scene, size, size), plain) / asked
            assert abs(widths.mean() - 1.0) <= 0.15 and widths.min() >= 0.85, (rotation, mode, widths.mean(),
                                                                                  widths.min())


def test_pixel_width_outline_is_the_same_at_two_distances(addon, scene):
    from shaderdemo_addon.blender.demos import add_camera

    scene.shaderdemo.background_color = BLUE_BACKGROUND
    add_camera(scene, (0.0, -6.0, 0.0))
    widths = []
    for distance in (0.0, 8.0):
        ball = sphere(scene, name=f"Ball{distance}", segments=64, rings=32, color=(1, 1, 1, 1))
        ball.location = (0.0, distance, 0.0)
        settings = ball.shaderdemo
        settings.outline.enabled, settings.outline.color = True, tuple(MAGENTA)
        settings.outline.width, settings.outline.width_mode = 4.0, "PIXELS"
        image = addon.render_image(scene, 160, 160)
        outline, _, surface = classify(image)
        row = outline[80]
        left_edge = np.nonzero(row)[0]
        run = left_edge[left_edge < 80]
        widths.append(len(run))
        assert surface[80].any()
        bpy.data.objects.remove(ball)
    assert abs(widths[0] - widths[1]) <= 1 and 3 <= widths[0] <= 5, widths


def test_world_width_outline_scales_with_distance(addon, scene):
    from shaderdemo_addon.blender.demos import add_camera

    scene.shaderdemo.background_color = BLUE_BACKGROUND
    add_camera(scene, (0.0, -6.0, 0.0))
    widths = []
    for distance in (0.0, 8.0):
        ball = sphere(scene, name=f"World{distance}", segments=64, rings=32)
        ball.location = (0.0, distance, 0.0)
        ball.shaderdemo.outline.enabled, ball.shaderdemo.outline.color = True, tuple(MAGENTA)
        ball.shaderdemo.outline.width = 0.15
        outline, _, _ = classify(addon.render_image(scene, 160, 160))
        widths.append(int(outline[80, :80].sum()))
        bpy.data.objects.remove(ball)
    assert widths[0] > widths[1] + 1


def test_screen_space_outline_finds_silhouette_and_creases(addon, scene):
    ortho_camera(scene, 3.0)
    ob = cube_with_hull(scene, width=2.0)
    ob.shaderdemo.outline.mode = "SCREEN"
    ob.rotation_euler = (0.5, 0.3, 0.7)
    image = addon.render_image(scene, 96, 96)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["cel_objects", "outline_flood", "outline_edges"]
    assert "scene_normal" in {t["name"] for t in stats["textures"]}
    outline, background, surface = classify(image)
    surface &= image[..., 1] > 1e-3  # not the anti-aliased rim: magenta over blue, (c, 0, 1)
    padded = np.pad(background, 1)
    touches_background = padded[:-2, 1:-1] | padded[2:, 1:-1] | padded[1:-1, :-2] | padded[1:-1, 2:]
    assert not (surface & touches_background).any()
    # inner creases: outline pixels that touch no background (the cube's visible edges between faces)
    inner = outline & ~touches_background & ~np.pad(touches_background, 2)[2:-2, 2:-2]
    assert inner.sum() > 20


def test_no_outline_no_outline_pass_and_no_cel_no_cel_shader(addon, scene, fresh_shaders):
    ortho_camera(scene)
    ball = sphere(scene, segments=16, rings=8)
    sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    addon.render_image(scene, 32, 32)  # fresh_shaders: nothing compiled yet
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["draw_calls"] == 1
    assert {t["name"] for t in stats["textures"]} == {"scene_color", "scene_depth"}
    assert [name.split("[")[0] for name in stats["shaders_compiled"]] == ["lit"]  # one variant of the lit shader
    assert not [name for name in fresh_shaders.compiled_names if "cel" in name or "outline" in name]
    ball.shaderdemo.shading_model = "CEL"
    addon.render_image(scene, 32, 32)
    assert [name.split("[")[0] for name in addon.last_frame_stats()["shaders_compiled"]] == ["cel"]
    ball.shaderdemo.outline.enabled = True
    addon.render_image(scene, 32, 32)
    assert addon.last_frame_stats()["passes"] == ["cel_objects", "outline_hulls"]
    assert addon.last_frame_stats()["draw_calls"] == 2  # the hull is one extra draw of the same buffers


def test_outline_composes_with_wave_and_blur(addon, scene):
    ortho_camera(scene, 3.0, rotation=Euler((0.6, 0.0, 0.0)), location=(0.0, -4.0, 6.0))
    ob = cube_with_hull(scene, width=0.06)
    ob.shaderdemo.wave.enabled, ob.shaderdemo.wave.height = True, 0.2
    scene.frame_set(1)
    a = addon.render_image(scene, 64, 64)
    scene.frame_set(9)
    b = addon.render_image(scene, 64, 64)
    outline_a, outline_b = classify(a)[0], classify(b)[0]
    assert (outline_a != outline_b).any()  # the hull waves with the surface
    scene.shaderdemo.blur.enabled = True
    addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"][:3] == ["cel_objects", "outline_hulls", "blur_downscale"]
    scene.frame_set(1)


def test_cel_object_without_any_light_draws_its_lowest_band(addon, scene):
    """Found by the whole-scene fuzz: with no light the cel shader's soft-edge switch is compiled
    out, and setting it stopped the frame ('uniform cel_soft not found')."""
    ortho_camera(scene)
    ob = cube(scene, size=1.0)
    ob.shaderdemo.shading_model = "CEL"
    image = addon.render_image(scene, 16, 16)
    assert image[8, 8, :3] == pytest.approx([0.8 * 0.2] * 3, abs=1e-6)  # grey x the lowest factor
