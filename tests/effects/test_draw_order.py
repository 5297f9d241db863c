"""Front-to-back order of the opaque surface draws (effects/lit/draw_order.py): the order itself on
depth ranges (apart: nearest first; closer than the margin, chained through a floor, or in a cluster
too large: the order they had); and images that it leaves as the snapshot's order draws them, to the
bit: coplanar surfaces (the first drawn stays, where drawing the nearer first would show the other),
an object straddling the camera plane, a mirrored instance, cel and lit passes, the depth-precision
sweep's planes closer than float32 can tell, a waved surface, an object or a camera that moves across
the shutter; and the stats
that say which rule ran and how many objects it moved."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from helpers import depth_cases
from helpers.camera_effects import quad, unlit
from helpers.renders import load_exr, render_to_exr
from helpers.scenes import bmesh_object, link, material, ortho_camera, sphere, sun
from shaderdemo_addon.effects.lit import draw_order
from shaderdemo_addon.effects.lit.draw_order import (BACK_TO_FRONT, DEPTH_MARGIN, FRONT_TO_BACK, SNAPSHOT,
                                                    draw_sequence)

RED, GREEN = (1.0, 0.0, 0.0, 1.0), (0.0, 1.0, 0.0, 1.0)


@pytest.fixture
def rule():
    """Sets draw_order's module switches for one test; puts them back after it."""
    kept = draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO

    def use(name: str, interleave_up_to: int = kept[1]) -> None:
        draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO = name, interleave_up_to

    yield use
    draw_order.DRAW_ORDER, draw_order.INTERLEAVE_UP_TO = kept


def sequence(ranges, rule_name=FRONT_TO_BACK) -> list:
    low, high = np.array(ranges, dtype=np.float64).T
    return draw_sequence(low, high, rule_name).tolist()


def test_ranges_apart_go_nearest_first_or_farthest_first():
    ranges = [(0.7, 0.8), (0.1, 0.2), (0.4, 0.5), (0.3, 0.35)]
    assert sequence(ranges) == [1, 3, 2, 0]
    assert sequence(ranges, BACK_TO_FRONT) == [0, 2, 3, 1]
    assert sequence(ranges, SNAPSHOT) == [0, 1, 2, 3]


def test_overlapping_ranges_keep_their_order_and_a_floor_pins_only_itself():
    assert sequence([(0.5, 0.7), (0.2, 0.6)]) == [0, 1]  # they meet: the first stays first
    # a floor (1) meeting everything: 0 before it, 2 and 3 after it, and those two nearest first
    ranges = [(0.5, 0.6), (0.0, 1.0), (0.2, 0.3), (0.1, 0.15)]
    assert sequence(ranges) == [0, 1, 3, 2]
    assert sequence(ranges, BACK_TO_FRONT) == [0, 1, 2, 3]
    # chains: 0 meets 1 and 1 meets 2 (not 0 and 2): one cluster, each meeting pair in order
    assert sequence([(0.4, 0.5), (0.3, 0.45), (0.2, 0.35), (0.0, 0.1)]) == [3, 0, 1, 2]


def test_ranges_closer_than_the_margin_keep_their_order():
    near = 0.5
    assert sequence([(near + DEPTH_MARGIN / 2, 0.6), (0.4, near)]) == [0, 1]
    assert sequence([(near + DEPTH_MARGIN * 2, 0.6), (0.4, near)]) == [1, 0]
    assert DEPTH_MARGIN == 64 * float(np.spacing(np.float32(0.75)))  # 64 float32 steps below 1


def test_a_cluster_larger_than_the_limit_keeps_its_order(monkeypatch):
    ranges = [(0.5 - 0.01 * i, 0.6 - 0.01 * i) for i in range(6)]  # each meets the next: one chain
    far = [(0.9, 0.95)]
    assert sequence(far + ranges) == [1, 2, 3, 4, 5, 6, 0]  # in order inside: the chain, then the far one
    ranges = [(0.5 - 0.2 * (i % 2), 0.55 - 0.2 * (i % 2)) for i in range(4)] + [(0.0, 1.0)]
    assert sequence(ranges) == [1, 3, 0, 2, 4]
    monkeypatch.setattr(draw_order, "MAX_CLUSTER", 4)
    assert sequence(ranges) == [0, 1, 2, 3, 4]


def plane_mesh(name: str, quads) -> bpy.types.Mesh:
    """A mesh of the given quads, each four corners."""
    mesh = bpy.data.meshes.new(name)
    vertices = [corner for q in quads for corner in q]
    mesh.from_pydata(vertices, [], [tuple(range(4 * i, 4 * i + 4)) for i in range(len(quads))])
    return mesh


SHARED = [(-1.0, 2.0, -1.0), (1.0, 2.0, -1.0), (1.0, 2.0, 1.0), (-1.0, 2.0, 1.0)]  # facing -Y, at y = 2
NEARER = [(1.6, -1.0, -1.5), (2.2, -1.0, -1.5), (2.2, -1.0, -0.9), (1.6, -1.0, -0.9)]  # off to the side, nearer


def order_scene(scene, second_made_first: bool = False):
    """A perspective camera at y = -8 looking along +Y. 'First' (red) and 'Second' (green) share the quad
    SHARED bit for bit (equal depths: the first drawn stays); Second also has a quad nearer the camera, so
    drawing the nearest first would draw Second first. Behind them a row of spheres made farthest first
    (one mirrored with a rim light, one cel shaded), and a long bar from behind the camera to beside the
    quad."""
    data = bpy.data.cameras.new("OrderCamera")
    data.clip_start, data.clip_end = 0.1, 100.0
    camera = link(scene, "OrderCamera", data)
    camera.location, camera.rotation_euler = (0.0, -8.0, 0.0), (np.pi / 2, 0.0, 0.0)
    scene.camera = camera
    scene.render.resolution_x = scene.render.resolution_y = 64
    planes = [("First", RED, [SHARED]), ("Second", GREEN, [SHARED, NEARER])]
    for name, color, quads in planes[::-1] if second_made_first else planes:
        mesh = plane_mesh(name, quads)
        mesh.materials.append(material(name, color))
        unlit(link(scene, name, mesh))
    for i in range(4):  # y = 14, 11, 8, 5: made farthest first
        ob = sphere(scene, f"Row{i}", radius=1.2, segments=24, rings=12, color=(0.3 + 0.2 * i, 0.6, 0.4, 1.0))
        ob.location = (-1.0 + 0.7 * i, 14.0 - 3.0 * i, -0.2 * i)
        if i == 1:
            ob.scale = (-1.0, 1.0, 1.0)  # mirrored: its faces' winding reversed
            ob.shaderdemo.rim.enabled = True  # a variant of its own
        if i == 2:
            ob.shaderdemo.shading_model = "CEL"
    bar = quad(scene, "Bar", -0.3, 0.3, -12.0, 6.0, 0.0, (0.2, 0.4, 1.0, 1.0))
    bar.location, bar.rotation_euler = (-2.6, 0.0, -1.4), (0.0, 0.3, 0.0)  # from y = -12 (behind) to 6
    bpy.data.objects["Row3"].data.materials[0].use_backface_culling = True
    scene.shaderdemo.sampling.render_samples = 1


def test_every_rule_draws_the_snapshot_order_image(addon, scene, rule):
    order_scene(scene)
    sun(scene, "Sun", (1.0, 1.0, 1.0), (0.3, -1.0, 0.6))
    images, moved = {}, {}
    for name, interleave in ((SNAPSHOT, 0), (FRONT_TO_BACK, 0), (BACK_TO_FRONT, 0), (FRONT_TO_BACK, 64)):
        rule(name, interleave)  # 0: each variant's group ordered within itself; 64: across the variants
        images[name, interleave] = addon.render_image(scene)
        stats = addon.last_frame_stats()
        assert stats["draw_order"] == name
        moved[name, interleave] = stats["draw_order_passes"]
    for key, image in images.items():
        assert np.array_equal(image, images[SNAPSHOT, 0]), key
    lit, cel = ({key: passes[name] for key, passes in moved.items()} for name in ("lit_objects", "cel_objects"))
    assert lit[SNAPSHOT, 0] == {"moved": 0, "shader_binds": 2} and cel[SNAPSHOT, 0] == {"moved": 0, "shader_binds": 1}
    # the rim sphere's variant is drawn after the others' group, or (across the variants) between the
    # spheres nearer and farther than it: one bind more
    assert lit[FRONT_TO_BACK, 0] == {"moved": 3, "shader_binds": 2}  # Row3 and the bar before Row0
    assert lit[FRONT_TO_BACK, 64] == {"moved": 4, "shader_binds": 3}  # ... and Row1 before Row0 too
    assert lit[BACK_TO_FRONT, 0]["moved"] >= 2 and cel[BACK_TO_FRONT, 0]["moved"] == 0  # one cel object
    image = images[SNAPSHOT, 0]
    shared = image[26:38, 28:36]  # inside SHARED on screen
    assert np.abs(shared - RED).max() <= 1e-6  # the first drawn stays: Second would cover it if drawn first
    assert np.any(np.all(np.abs(image - GREEN) <= 1e-6, axis=-1))  # Second's nearer quad is drawn
    assert np.any(np.all(np.abs(image[..., :3] - (0.2, 0.4, 1.0)) <= 1e-6, axis=-1))  # and the bar


def test_the_first_made_coplanar_surface_stays_in_either_order(addon, scene, rule):
    """The same scene with Second made first: Second stays on the shared quad (the rule follows the
    order the surfaces had, not their distance)."""
    order_scene(scene, second_made_first=True)
    rule(FRONT_TO_BACK)
    image = addon.render_image(scene)
    assert np.abs(image[26:38, 28:36] - GREEN).max() <= 1e-6
    rule(SNAPSHOT)
    assert np.array_equal(addon.render_image(scene), image)


def test_planes_closer_than_float32_keep_their_order_those_apart_are_moved(addon, scene, rule):
    """The depth-precision sweep's back-first cases: where the planes are less than half a float32 step
    apart the image is the snapshot order's; they are moved (the front plane drawn first, shown
    everywhere) exactly where their depths are more than the margin apart."""
    depth_cases.build(scene)
    counts = {"close": 0, "kept": 0, "moved": 0}
    for case in depth_cases.cases():
        if case[4] != "back_first" or case[5] != "oblique":
            continue
        depth_cases.set_case(scene, case)
        start, end, distance, gap = case[:4]
        apart = (end / (end - start)) * (start / distance - start / (distance + gap))  # window depths, float64
        rule(FRONT_TO_BACK)
        sorted_image = addon.render_image(scene)
        moved = addon.last_frame_stats()["draw_order_passes"]["lit_objects"]["moved"]
        if depth_cases.separation_in_ulps(case) < 0.5:
            rule(SNAPSHOT)
            assert np.array_equal(sorted_image, addon.render_image(scene)), depth_cases.key(case)
            counts["close"] += 1
        if apart < DEPTH_MARGIN / 2:
            assert moved == 0, depth_cases.key(case)
            counts["kept"] += 1
        elif apart > DEPTH_MARGIN * 2:
            assert moved == 2 and depth_cases.front_share(sorted_image) == 1.0, depth_cases.key(case)
            counts["moved"] += 1
    assert counts["close"] >= 30 and counts["kept"] >= counts["close"] and counts["moved"] >= 20, counts


def test_an_object_moving_across_the_shutter_keeps_its_place(addon, scene, rule):
    """Made in the order far, mover, near: without motion blur near and far swap (the mover is apart
    from both); with it the mover may be anywhere during the shutter, so each keeps its order to it."""
    camera = ortho_camera(scene, 8.0, location=(0.0, 0.0, 20.0))
    camera.data.clip_start, camera.data.clip_end = 0.1, 50.0
    scene.render.resolution_x = scene.render.resolution_y = 32
    quad(scene, "Far", -3.0, 1.0, -3.0, 1.0, -5.0, RED)
    mover = quad(scene, "Mover", -1.0, 1.0, -1.0, 1.0, 0.0, (1.0, 1.0, 1.0, 1.0))
    quad(scene, "Near", -1.0, 3.0, -1.0, 3.0, 5.0, GREEN)
    for frame, x in ((1, -2.0), (3, 2.0)):
        mover.location.x = x
        mover.keyframe_insert("location", index=0, frame=frame)
    scene.frame_set(2)
    scene.shaderdemo.sampling.render_samples = 4
    rule(FRONT_TO_BACK)
    addon.render_image(scene)
    assert addon.last_frame_stats()["draw_order_passes"]["lit_objects"]["moved"] == 2  # near, mover, far
    scene.render.use_motion_blur = True
    blurred = addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert stats["camera_effects"]["moving_objects"] == 1
    assert stats["draw_order_passes"]["lit_objects"]["moved"] == 0
    rule(SNAPSHOT)
    assert np.array_equal(addon.render_image(scene), blurred)
    mover.animation_data_clear()  # now the camera moves: every object keeps its order
    for frame, y in ((1, -0.5), (3, 0.5)):
        camera.location.y = y
        camera.keyframe_insert("location", index=1, frame=frame)
    scene.frame_set(2)
    rule(FRONT_TO_BACK)
    addon.render_image(scene)
    stats = addon.last_frame_stats()
    assert stats["camera_effects"]["camera_moves"] and stats["camera_effects"]["moving_objects"] == 0
    assert stats["draw_order_passes"]["lit_objects"]["moved"] == 0


def test_a_waved_surface_reaches_as_far_as_its_height(addon, scene, rule):
    """A plane made first under a box: flat, the box (nearer, apart) is drawn first; waved 0.6 high, its
    range reaches the box's and the two keep their order. The images are the snapshot order's."""
    camera = ortho_camera(scene, 6.0, location=(0.0, 0.0, 10.0))
    camera.data.clip_start, camera.data.clip_end = 0.1, 20.0
    scene.render.resolution_x = scene.render.resolution_y = 32
    plane = quad(scene, "Waved", -2.0, 2.0, -2.0, 2.0, 0.0, RED)
    box = sphere(scene, "Above", radius=0.4, segments=12, rings=6, color=GREEN)
    box.location = (0.5, 0.5, 1.0)  # its bounds from 0.6 up
    for height, moved in ((0.0, 2), (0.6, 0)):
        plane.shaderdemo.wave.enabled, plane.shaderdemo.wave.height = height > 0.0, height
        rule(FRONT_TO_BACK)
        image = addon.render_image(scene)
        assert addon.last_frame_stats()["draw_order_passes"]["lit_objects"]["moved"] == moved, height
        rule(SNAPSHOT)
        assert np.array_equal(addon.render_image(scene), image)


def test_units_move_whole_and_keep_their_objects_order():
    """Consecutive instances of one mesh are one unit: the units go nearest first by their ranges' union,
    each unit's objects together in their order (what keeps an instanced draw whole)."""
    low, high = np.array([0.8, 0.7, 0.1, 0.5, 0.2]), np.array([0.85, 0.75, 0.15, 0.55, 0.25])
    unit = np.array([0, 0, 1, 2, 2])  # unit 0 spans 0.7..0.85, unit 2 spans 0.2..0.55
    assert draw_order.units_order(low, high, unit).tolist() == [2, 3, 4, 0, 1]
    assert draw_order.units_order(low, high, np.arange(5)).tolist() == draw_sequence(low, high).tolist()


def test_instances_of_one_mesh_stay_one_instanced_draw_in_any_order(addon, scene, rule):
    """Twelve instances in a row, listed farthest first: drawn nearest first one by one they would be
    twelve draws; as one unit they stay one instanced draw, and the image is the snapshot order's."""
    import bmesh

    points = bpy.data.meshes.new("Row")
    points.from_pydata([(0.0, 40.0 - 3.0 * i, 0.0) for i in range(12)], [], [])
    row = link(scene, "Row", points)
    row.instance_type = "VERTS"
    ball = bmesh_object(scene, "RowBall", lambda bm: bmesh.ops.create_icosphere(bm, subdivisions=2, radius=0.5))
    ball.data.materials.append(material("RowBall", (0.8, 0.6, 0.2, 1.0)))
    ball.parent = row
    sun(scene, "RowSun", (1.0, 1.0, 1.0), (0.3, -0.5, 1.0))
    camera = link(scene, "RowCamera", bpy.data.cameras.new("RowCamera"))
    camera.location, camera.rotation_euler = (4.0, -6.0, 2.0), (np.radians(85.0), 0.0, np.radians(-8.0))
    scene.camera = camera
    images = {}
    for order in (SNAPSHOT, FRONT_TO_BACK):
        rule(order)
        images[order] = addon.render_image(scene, 64, 48)
        stats = addon.last_frame_stats()
        assert stats["pass_draw_calls"]["lit_objects"] == 1 and stats["instanced_objects"] >= 12, stats["pass_instanced"]
    assert np.array_equal(images[SNAPSHOT], images[FRONT_TO_BACK])


def test_f12_and_an_animation_render_draw_the_snapshot_order_image(addon, scene, rule, tmp_path):
    """The order scene at 8 samples through Blender's operator, one path after another in one process: an
    F12 written as EXR and an animation render of two frames draw, nearest first, the snapshot order's
    image, and the shared quad stays the first made's."""
    order_scene(scene)
    sun(scene, "Sun", (1.0, 1.0, 1.0), (0.3, -1.0, 0.6))
    scene.shaderdemo.sampling.render_samples = 8
    scene.frame_start, scene.frame_end = 1, 2
    settings = scene.render.image_settings
    frames = {}
    for name in (SNAPSHOT, FRONT_TO_BACK):
        rule(name)
        frames[name, "F12"] = render_to_exr(scene, tmp_path / f"{name}.exr", as_active=True)
        assert addon.last_frame_stats()["draw_order"] == name
        scene.render.filepath = str(tmp_path / f"{name}_")
        settings.file_format, settings.color_depth = "OPEN_EXR", "32"
        bpy.ops.render.render(animation=True, scene=scene.name)
        for n in (1, 2):
            frames[name, n] = load_exr(tmp_path / f"{name}_{n:04d}.exr")
    for key, image in frames.items():
        assert np.array_equal(image, frames[SNAPSHOT, "F12"]), key
    assert addon.last_frame_stats()["draw_order_passes"]["lit_objects"]["moved"] > 0
    assert np.abs(frames[FRONT_TO_BACK, "F12"][26:38, 28:36, :3] - RED[:3]).max() <= 1e-6
