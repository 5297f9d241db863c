"""Wave: the GLSL displacement and normals against float64, periodic time, composition, cost."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
import pytest
from helpers import gpu_probe
from helpers.scenes import mesh_object, ortho_camera, sun

from shaderdemo_addon.effects import wave

# float32 GPU sin/cos of arguments below ~30 rad: about 1e-5 absolute per unit of height x k.
POSITION_TOLERANCE = 2e-5
NORMAL_TOLERANCE = 1e-4


@pytest.mark.parametrize("mode", sorted(wave.MODES))
def test_gpu_displacement_and_normals_match_reference(addon, mode):
    rng = np.random.default_rng(3)
    positions = rng.uniform(-3.0, 3.0, size=(4000, 3))
    positions[0] = (0.0, 0.0, 0.5)  # the radial tip
    normals = rng.normal(size=(4000, 3))
    params = np.array([0.35, 2 * math.pi / 1.7, 4.2, wave.MODES[mode]])
    gpu_pos, gpu_nor = gpu_probe.wave_on_gpu(positions, normals, params)
    ref_pos, ref_nor = wave.wave_reference(positions, normals, params)
    assert np.abs(gpu_pos - ref_pos).max() < POSITION_TOLERANCE
    scale = np.maximum(np.abs(ref_nor).max(axis=1, keepdims=True), 1.0)
    assert (np.abs(gpu_nor - ref_nor) / scale).max() < NORMAL_TOLERANCE
    assert np.abs(ref_pos[:, 2] - positions[:, 2]).max() > 0.3  # the wave really moved vertices


def test_reference_normals_are_the_surface_normals():
    """n - n.z grad f is perpendicular to the displaced surface: check against finite differences."""
    for mode in wave.MODES.values():
        params = np.array([0.3, 2.0, 1.1, mode])
        xy = np.random.default_rng(5).uniform(-2, 2, size=(200, 2)) + 0.05
        eps = 1e-6
        base = np.column_stack([xy, np.zeros(len(xy))])
        up = np.tile([0.0, 0.0, 1.0], (len(xy), 1))
        p0, n0 = wave.wave_reference(base, up, params)
        px, _ = wave.wave_reference(base + [eps, 0, 0], up, params)
        py, _ = wave.wave_reference(base + [0, eps, 0], up, params)
        tangent_x, tangent_y = (px - p0) / eps, (py - p0) / eps
        n = n0 / np.linalg.norm(n0, axis=1, keepdims=True)
        assert np.abs(np.sum(n * tangent_x, axis=1)).max() < 1e-5
        assert np.abs(np.sum(n * tangent_y, axis=1)).max() < 1e-5


def grid(scene, name="Water", size=4.0, cuts=48):
    ob = mesh_object(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=cuts, y_segments=cuts,
                                                                   size=size / 2, calc_uvs=True))
    ob.shaderdemo.wave.enabled = True
    ob.shaderdemo.wave.height = 0.25
    ob.shaderdemo.wave.length = 1.5
    ob.shaderdemo.wave.speed = 1.0  # one wave per second: period 24 frames at 24 fps
    return ob


def waving_scene(scene):
    from mathutils import Euler

    ortho_camera(scene, 5.0, location=(0.0, -6.0, 6.0), rotation=Euler((math.radians(45), 0, 0)))
    water = grid(scene)
    sun(scene, "Key", (1, 1, 1), (0.6, -0.3, 1.0), 0.8)
    scene.render.fps, scene.render.fps_base = 24, 1.0
    return water


def test_wave_moves_the_lit_surface_and_costs_no_pass_or_extraction(addon, scene):
    water = waving_scene(scene)
    scene.frame_set(1)
    first = addon.render_image(scene, 64, 64)
    scene.frame_set(7)
    second = addon.render_image(scene, 64, 64)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects"] and stats["waves"] == 1
    assert stats["extracted"] == [] and stats["uploaded"] == []  # only uniforms changed
    assert np.abs(first - second).max() > 0.05
    water.shaderdemo.wave.height = 0.0
    flat = addon.render_image(scene, 64, 64)
    water.shaderdemo.wave.enabled = False
    assert np.array_equal(flat, addon.render_image(scene, 64, 64))  # height 0 == no wave, exactly
    assert addon.last_frame_stats()["waves"] == 0
    scene.frame_set(1)


def test_phase_wraps_so_time_is_periodic_and_far_frames_stay_smooth(addon, scene):
    waving_scene(scene)
    scene.frame_set(5)
    at_5 = addon.render_image(scene, 64, 64)
    assert np.array_equal(at_5, addon.render_image(scene, 64, 64))  # repeatable
    scene.frame_set(5 + 24 * 3)
    assert np.abs(addon.render_image(scene, 64, 64) - at_5).max() < 1e-5
    scene.frame_set(5 + 24 * 41666)  # frame 999 989: near 10^6, the same phase as frame 5
    far = addon.render_image(scene, 64, 64)
    assert np.isfinite(far).all()
    assert np.abs(far - at_5).max() < 1e-4  # no precision loss near frame 10^6
    scene.frame_set(1)


def test_wave_composes_with_wireframe_and_spot_light(addon, scene):
    water = waving_scene(scene)
    scene.shaderdemo.wireframe.enabled = True
    spot = bpy.data.lights.new("WaveSpot", "SPOT")
    spot.energy = 300.0
    spot.use_shadow = False
    spot_ob = bpy.data.objects.new("WaveSpot", spot)
    scene.collection.objects.link(spot_ob)
    spot_ob.location = (0.0, 0.0, 3.0)
    scene.frame_set(3)
    a = addon.render_image(scene, 64, 64)
    water.shaderdemo.wave.height = 0.0
    b = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"] == ["lit_objects", "wireframe"]
    # the wireframe follows the displaced surface: its lines move with the wave
    wire_a = np.all(a[..., :3] < 0.02, axis=-1)
    wire_b = np.all(b[..., :3] < 0.02, axis=-1)
    assert wire_a.sum() > 50 and (wire_a != wire_b).mean() > 0.02
    scene.frame_set(1)


def test_scene_without_waves_has_no_wave_work(addon, scene):
    ortho_camera(scene)
    grid(scene).shaderdemo.wave.enabled = False
    addon.render_image(scene, 16, 16)
    stats = addon.last_frame_stats()
    assert stats["waves"] == 0 and stats["passes"] == ["lit_objects"]
    assert not wave.free_clock_running()


def test_wave_widens_bounds(addon, scene):
    from shaderdemo_addon.blender.render_api import evaluated_depsgraph
    from shaderdemo_addon.render.renderer import get_renderer
    from shaderdemo_addon.effects import EFFECTS
    from shaderdemo_addon.scene.camera import camera_view_from_object
    from shaderdemo_addon.scene.snapshot import build_snapshot

    ortho_camera(scene)
    water = grid(scene)
    water.shaderdemo.wave.height = 0.5
    water.location.z = 1.0
    depsgraph = evaluated_depsgraph(scene)
    camera = camera_view_from_object(depsgraph, scene.camera.evaluated_get(depsgraph), 16, 16)
    snapshot = build_snapshot(depsgraph, camera, get_renderer().meshes, "RENDER", EFFECTS)
    corners = snapshot.objects[0].world_bounds()
    assert corners[:, 2].min() == pytest.approx(0.5) and corners[:, 2].max() == pytest.approx(1.5)
    assert corners[:, 0].min() == pytest.approx(-2.0) and corners[:, 0].max() == pytest.approx(2.0)


def test_free_clock_timer_only_while_a_free_running_wave_is_shown(addon, scene):
    from helpers.viewport import Viewport

    ortho_camera(scene)
    water = grid(scene)
    viewport = Viewport(scene, 16, 16)
    viewport.draw()
    assert not wave.free_clock_running()  # scene time: playback redraws, no timer
    scene.shaderdemo.wave.clock = "FREE"
    addon.render_image(scene, 16, 16)
    assert not wave.free_clock_running()  # a render uses scene time and starts no timer
    viewport.draw()
    assert wave.free_clock_running()
    water.shaderdemo.wave.enabled = False
    viewport.draw()
    assert wave._redraw_tick() is None  # the next tick sees no free-running wave and ends the timer
    wave.stop_free_clock()
    assert not wave.free_clock_running()
    viewport.free()
