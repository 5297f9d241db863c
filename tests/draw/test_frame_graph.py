"""The frame graph runs only what the scene needs; meshes, uploads and shaders are cached."""

from __future__ import annotations

import bpy
import numpy as np
from helpers.scenes import BACKGROUND, cube, ortho_camera, sphere, sun


def test_lights_only_scene_runs_only_the_lighting_pass(addon, scene):
    ortho_camera(scene)
    sphere(scene, segments=32, rings=16)
    sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"]
    assert {t["name"] for t in stats["textures"]} == {"scene_color", "scene_depth"}
    assert set(stats["ms"]) == {"lit_objects"}
    assert {"passes", "draw_calls", "triangles", "ms", "textures", "shaders_compiled"} <= set(stats)
    assert stats["triangles"] == 32 * 14 * 2 + 2 * 32 and stats["draw_calls"] == 1
    colour = next(t for t in stats["textures"] if t["name"] == "scene_color")
    assert colour == {"name": "scene_color", "size": [64, 64], "format": "RGBA32F", "bytes": 64 * 64 * 16}


def test_empty_scene_is_background_only(addon, scene):
    ortho_camera(scene)
    image = addon.render_image(scene, 16, 8)
    assert addon.last_frame_stats()["passes"] == ["background"]
    assert np.allclose(image, BACKGROUND, atol=1e-7)


def test_transparent_film_gives_zero_background_alpha(addon, scene):
    ortho_camera(scene)
    sphere(scene, segments=32, rings=16)
    scene.render.film_transparent = True
    image = addon.render_image(scene, 32, 32)
    assert image[0, 0, 3] == 0.0 and image[16, 16, 3] == 1.0


def test_world_colour_is_the_default_background(addon, scene):
    ortho_camera(scene)
    scene.shaderdemo.use_background_override = False
    scene.world = bpy.data.worlds.new("TestWorld")
    scene.world.color = (0.3, 0.1, 0.05)
    image = addon.render_image(scene, 8, 8)
    assert np.allclose(image[..., :3], (0.3, 0.1, 0.05), atol=1e-6)
    bpy.data.worlds.remove(scene.world)


def test_half_float_targets(addon, scene):
    ortho_camera(scene)
    sphere(scene, segments=32, rings=16)
    scene.shaderdemo.target_format = "RGBA16F"
    addon.render_image(scene, 32, 32)
    colour = next(t for t in addon.last_frame_stats()["textures"] if t["name"] == "scene_color")
    assert colour["format"] == "RGBA16F" and colour["bytes"] == 32 * 32 * 8


def test_wireframe_draws_real_edges_only(addon, scene):
    ortho_camera(scene, 2.0)
    cube(scene, size=1.0)  # seen face-on: a square with its 4 edges, no diagonal
    sun(scene, "Key", (1, 1, 1), (0, 0, 1), 0.5)
    scene.shaderdemo.wireframe.enabled = True
    scene.shaderdemo.wireframe.color = (1.0, 0.0, 1.0)
    image = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"] == ["lit_objects", "wireframe"]
    magenta = (image[..., 0] > 0.9) & (image[..., 1] < 0.1) & (image[..., 2] > 0.9)
    rows, cols = np.nonzero(magenta)
    assert magenta.sum() > 4 * 25  # four edges of ~32 px
    assert rows.min() >= 14 and rows.max() <= 49 and cols.min() >= 14 and cols.max() <= 49
    diagonal = [magenta[i, i] or magenta[i, 63 - i] for i in range(22, 42)]
    assert not any(diagonal), "a triangulation diagonal was drawn"
    scene.shaderdemo.wireframe.enabled = False
    addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"] == ["lit_objects"]


def test_static_scene_second_frame_does_no_extraction_upload_or_compile(addon, scene):
    ortho_camera(scene, 8.0)
    objects = [sphere(scene, name=f"Ball{i}", segments=16, rings=8) for i in range(10)]
    for i, ob in enumerate(objects):
        ob.location = (i % 5 * 1.5 - 3, i // 5 * 2 - 1, 0)
    sun(scene, "Key", (1, 1, 1), (0, 0, 1))
    first = addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert sorted(stats["extracted"]) == sorted(o.name for o in objects)
    assert sorted(stats["uploaded"]) == sorted(o.name for o in objects)
    second = addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert stats["extracted"] == [] and stats["uploaded"] == [] and stats["shaders_compiled"] == []
    assert np.array_equal(first, second)

    # Editing one mesh re-extracts that mesh only.
    mesh = objects[3].data
    positions = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.attributes["position"].data.foreach_get("vector", positions)
    mesh.attributes["position"].data.foreach_set("vector", positions * 1.3)
    mesh.update()
    third = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["extracted"] == [objects[3].name]
    assert not np.array_equal(second, third)

    # Moving an object is a transform change only: nothing re-extracted, the image moves.
    objects[0].location.z += 0.5
    objects[0].location.x += 0.5
    fourth = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["extracted"] == []
    assert not np.array_equal(third, fourth)


def test_animated_modifier_is_re_extracted_on_frame_change(addon, scene):
    ortho_camera(scene, 3.0)
    grid = cube(scene, size=1.0)
    sub = grid.modifiers.new("Subdivide", "SUBSURF")
    sub.levels = 2
    wave = grid.modifiers.new("Wave", "WAVE")
    wave.height = 0.3
    sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0))
    scene.frame_set(1)
    a = addon.render_image(scene, 48, 48)
    scene.frame_set(10)
    b = addon.render_image(scene, 48, 48)
    assert addon.last_frame_stats()["extracted"] == [grid.name]
    assert not np.array_equal(a, b)
    scene.frame_set(1)


def test_deleted_object_leaves_the_cache_and_the_frame(addon, scene):
    ortho_camera(scene, 3.0)
    doomed = cube(scene, name="Doomed", size=1.0)
    addon.render_image(scene, 32, 32)
    bpy.data.objects.remove(doomed)
    image = addon.render_image(scene, 32, 32)
    assert addon.last_frame_stats()["objects"] == 0
    assert np.allclose(image, BACKGROUND, atol=1e-7)


def test_post_chain_follows_the_colour_from_effect_to_effect():
    """The frame's colour moves along the post chain: each push_color is the next one's input, and the
    frame's output is where the colour ends (an effect that writes its own target is not dropped)."""
    from shaderdemo_addon.draw.frame_graph import SCENE_COLOR, FrameGraph, TargetSpec

    graph = FrameGraph({SCENE_COLOR: TargetSpec("RGBA32F"), "fogged": TargetSpec("RGBA32F"),
                        "blurred": TargetSpec("RGBA32F")})
    assert graph.color_input() == graph.output == SCENE_COLOR
    graph.push_color("fogged")
    assert graph.color_input() == "fogged"
    graph.push_color("blurred")
    assert graph.color_input() == graph.output == "blurred"
    try:
        graph.push_color("undeclared")
    except KeyError as error:
        assert "undeclared" in str(error)
    else:
        raise AssertionError("push_color accepted an undeclared target")
