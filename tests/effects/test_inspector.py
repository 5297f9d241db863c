"""Pass inspector: every stage the frame produced can be shown, and looks unlike the final image."""

from __future__ import annotations

import bmesh
import numpy as np
from helpers.scenes import cube, mesh_object, ortho_camera, sun, unit

from shaderdemo_addon.blender.demos import set_material_color
from shaderdemo_addon.effects.lit import shade_reference
from shaderdemo_addon.scene.lights import SunLight


def busy_scene(scene):
    ortho_camera(scene, 6.0)
    floor = mesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=3.0),
                color=(1, 1, 1, 1), smooth=False)
    box = cube(scene, size=1.0)
    box.location = (0.0, 0.0, 0.5)
    sun(scene, "Key", (1, 1, 1), (0.6, 0.3, 1.0), 0.8, shadow=True)
    scene.shaderdemo.blur.enabled = True
    scene.shaderdemo.blur.strength = 0.5  # at full mix the final image is the vertical pass upscaled
    return floor


def test_every_listed_stage_is_shown_and_differs_from_the_final_image(addon, scene):
    busy_scene(scene)
    final = addon.render_image(scene, 64, 64)
    stages = addon.last_frame_stats()["stages"]
    assert stages == ["FINAL", "SCENE_DEPTH", "NORMALS", "LIGHT_INTENSITY", "SHADOW_MAP", "SHADOW_CASCADES",
                      "BLUR_DOWNSCALE", "BLUR_HORIZONTAL", "BLUR_VERTICAL", "RENDER_PASS"]  # no outline hull: nothing has one
    for stage in stages[1:]:
        scene.shaderdemo.inspector.stage = stage
        shown = addon.render_image(scene, 64, 64)
        stats = addon.last_frame_stats()
        assert stats["passes"][-1] == "inspect" and stage in stats["stages"], stage
        assert np.abs(shown - final).max() > 0.01, stage
        assert np.isfinite(shown).all()
    scene.shaderdemo.inspector.stage = "SHADOW_MAP"
    shadow_view = addon.render_image(scene, 64, 64)
    assert shadow_view[..., 0].std() > 0.01  # the caster stands out of the map


def test_a_stage_the_frame_did_not_produce_falls_back_to_the_final_image(addon, scene):
    busy_scene(scene)
    scene.shaderdemo.blur.enabled = False
    final = addon.render_image(scene, 32, 32)
    assert "BLUR_HORIZONTAL" not in addon.last_frame_stats()["stages"]
    scene.shaderdemo.inspector.stage = "BLUR_HORIZONTAL"
    shown = addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert "inspect" not in stats["passes"] and any("inspector" in w for w in stats["warnings"])
    assert np.array_equal(shown, final)


def test_light_intensity_is_the_light_before_the_base_colour(addon, scene):
    """The floor's light, read from the inspector, against the float64 Lambert + ambient: the base
    colour (dark red here) is not in it, and the cube's shadow is."""
    floor = busy_scene(scene)
    scene.shaderdemo.blur.enabled = False
    set_material_color(floor.active_material, (0.5, 0.1, 0.1, 1.0))
    final = addon.render_image(scene, 64, 64)
    scene.shaderdemo.inspector.stage = "LIGHT_INTENSITY"
    light = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"][-1] == "inspect"
    expected = shade_reference(np.array([0.0, 0.0, 1.0]), 1.0, [SunLight("Key", unit((0.6, 0.3, 1.0)), np.full(3, 0.8))],
                               ambient=[0.2] * 3)
    corner = light[2:6, 2:6, :3]  # floor, far from the cube and its shadow
    assert np.abs(corner - expected).max() < 2e-3  # an RGBA16F target: ~1e-3 steps near 1
    assert np.abs(final[2:6, 2:6, :3] - expected * np.array([0.5, 0.1, 0.1])).max() < 2e-3
    on_floor = np.abs(final[..., 0] - 5.0 * final[..., 1]) < 0.02  # red = 5 x green: the floor's base colour
    floor_light = light[..., 0][on_floor]
    assert floor_light.min() < 0.5 * expected[0]  # the shadow is in the light


def test_outline_hull_alone_is_the_enlarged_silhouette(addon, scene):
    ortho_camera(scene, 4.0)
    box = cube(scene, size=1.2, color=(1.0, 1.0, 1.0, 1.0))
    box.shaderdemo.outline.enabled = True
    box.shaderdemo.outline.color = (1.0, 0.0, 1.0)
    box.shaderdemo.outline.width = 0.2
    sun(scene, "Key", (1, 1, 1), (0.5, 0.3, 1.0), 0.8)
    final = addon.render_image(scene, 64, 64)
    assert "OUTLINE_HULL" in addon.last_frame_stats()["stages"]
    scene.shaderdemo.inspector.stage = "OUTLINE_HULL"
    hull = addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert stats["passes"][-2:] == ["outline_hull_alone", "inspect"]
    magenta = np.all(np.abs(hull[..., :3] - (1.0, 0.0, 1.0)) < 1e-3, axis=-1)
    white = np.all(np.abs(hull[..., :3] - 1.0) < 1e-3, axis=-1)
    assert (magenta | white).all()  # the hulls alone over white: no lit cube in it
    covered = np.any(np.abs(final[..., :3] - (0.1, 0.2, 0.3)) > 1e-3, axis=-1)  # cube + outline in the final
    outline = np.all(np.abs(final[..., :3] - (1.0, 0.0, 1.0)) < 1e-3, axis=-1)
    assert (magenta == covered).mean() > 0.99  # the silhouette of cube and outline
    assert magenta.sum() > (covered & ~outline).sum()  # bigger than the cube itself


def test_normals_view_shows_world_normals_as_colour_and_runs_no_outline_pass(addon, scene):
    busy_scene(scene)
    scene.shaderdemo.blur.enabled = False
    scene.shaderdemo.inspector.stage = "NORMALS"
    normals = addon.render_image(scene, 64, 64)
    assert "outline_edges" not in addon.last_frame_stats()["passes"]  # no object has a screen outline
    up = np.array([0.5, 0.5, 1.0])  # n = +Z as n * 0.5 + 0.5
    assert np.abs(normals[2:6, 2:6, :3] - up).max() < 2e-3  # the floor
    assert np.abs(normals[31:33, 31:33, :3] - up).max() < 2e-3  # the cube's top, seen from above
