"""Samples per pixel (effects/sampling, render/sampling.py): convergence to pixel coverage, one sample is
the unjittered image, static work once per frame, exact premultiplied alpha, F12 and -a, cancelling
between samples, the boundary, and the viewport's accumulation. Later samples shade only what changes
(render/sparse_samples.py): against every pixel shaded in every sample the edges are the same samples
and the rest is within the rule's bilinear bound; the edge error against 64 samples stays where
every-pixel shading has it; what makes every sample shade every pixel (depth of field, render passes,
a pass that is not sparse, an effect's own reason, a wide film filter) does, named in the stats; F12
and the viewport's accumulation reuse the first sample too."""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import bpy
import numpy as np
import pytest

from helpers.scenes import cube, ortho_camera, sphere, sun
from helpers.viewport import Viewport

from shaderdemo_addon.blender import engine
from shaderdemo_addon.render.renderer import get_renderer
from shaderdemo_addon.effects.sampling import SPARSE_COLOR_CURVATURE, sample_offsets
from shaderdemo_addon.render import sparse_samples
from shaderdemo_addon.scene.snapshot import read_frame_values
from shaderdemo_addon import effects

SIZE = 48
FACTOR = 8  # the coverage reference: one sample per pixel at 8x the resolution, box-filtered down


def edge_scene(scene):
    """An unlit white square turned 30 degrees and a lit sphere: edges at every slope."""
    ortho_camera(scene)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    square = cube(scene, "Square", size=1.2, color=(1.0, 1.0, 1.0, 1.0))
    square.rotation_euler = (0.0, 0.0, math.radians(30.0))
    square.location = (-0.35, 0.2, 0.0)
    square.shaderdemo.shading_model = "UNLIT"
    ball = sphere(scene, "Ball", radius=0.45, segments=48, rings=24, color=(0.9, 0.3, 0.1, 1.0))
    ball.location = (0.6, -0.5, 1.0)
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, 0.2, 1.0))
    return square


def render(addon, scene, samples, size=SIZE):
    scene.shaderdemo.sampling.render_samples = samples
    return addon.render_image(scene, size, size)


def box_down(image, factor):
    h, w = image.shape[0] // factor, image.shape[1] // factor
    return image.reshape(h, factor, w, factor, -1).mean(axis=(1, 3))


def edge_mask(fine, factor):
    """Pixels an edge passes through: their factor x factor block of the fine image is not uniform."""
    h, w = fine.shape[0] // factor, fine.shape[1] // factor
    blocks = fine.reshape(h, factor, w, factor, -1)
    return (blocks.max(axis=(1, 3)) - blocks.min(axis=(1, 3))).max(axis=-1) > 1e-3


def rmse(a, b, mask):
    return float(np.sqrt(np.mean((a[mask][:, :3] - b[mask][:, :3]) ** 2)))


def test_offsets_follow_the_filter():
    offsets = sample_offsets(0, 4096, 1.5)
    assert np.allclose(offsets[0], [0.0, -0.1846], atol=1e-3)  # Halton point 1: (1/2, 1/3) through the filter
    assert np.abs(offsets).max() <= 1.5  # Blackman-Harris of radius filter_size
    # the filter's spread: Blackman-Harris of radius r has a standard deviation of 0.2770 r
    assert np.allclose(offsets.std(axis=0), 0.2770 * 1.5, rtol=0.02)
    assert np.array_equal(sample_offsets(3, 5, 1.5), offsets[3:8])  # the viewport continues the sequence


def test_samples_converge_to_coverage(addon, scene):
    edge_scene(scene)
    one, eight, many = (render(addon, scene, n) for n in (1, 8, 64))
    fine = render(addon, scene, 1, SIZE * FACTOR)
    reference = box_down(fine, FACTOR)
    mask = edge_mask(fine, FACTOR)
    assert mask.sum() > 100
    error_1, error_8 = rmse(one, many, mask), rmse(eight, many, mask)
    assert error_8 <= 0.35 * error_1, (error_1, error_8)
    assert rmse(many, reference, mask) <= 0.05, rmse(many, reference, mask)
    near = mask.copy()  # the filter (radius 1.5 px) reaches 2 pixels from an edge: further, the same shading
    for axis in (0, 1):
        for shift in (-2, -1, 1, 2):
            near |= np.roll(mask, shift, axis=axis)
    assert np.abs(many[~near] - reference[~near]).max() < 2e-3


def test_one_sample_is_the_unjittered_image(addon, scene):
    """One sample runs the frame graph's passes as a frame always ran them (the other tests' references
    hold with render_samples = 1, the conftest's). Without jitter (filter size 0) two samples through the
    float accumulation give that image to the bit; the viewport's first redraw of 16 shows its first
    jittered sample alone."""
    edge_scene(scene)
    one = render(addon, scene, 1)
    stats = addon.last_frame_stats()
    assert (stats["samples"], stats["pass_runs"]["lit_objects"]) == (1, 1)
    scene.render.filter_size = 0.0
    assert np.array_equal(render(addon, scene, 2), one)
    assert addon.last_frame_stats()["pass_runs"]["lit_objects"] == 2
    scene.render.filter_size = 1.5
    jittered = render(addon, scene, 2)
    assert not np.array_equal(jittered, one) and np.abs(jittered - one).max() > 0.1


def test_static_work_runs_once_per_frame(addon, scene):
    edge_scene(scene)
    sun(scene, "Shadowed", (0.5, 0.5, 0.5), (0.5, -0.3, 1.0), shadow=True)
    floor = cube(scene, "Floor", size=4.0)
    floor.scale.z = 0.01
    floor.location.z = -1.0
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.shaderdemo.outline.enabled = ob.name == "Ball"
    image = render(addon, scene, 8)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    assert stats["samples"] == 8
    assert sorted(stats["extracted"]) == sorted(ob.name for ob in scene.objects if ob.type == "MESH")  # once each
    runs = stats["pass_runs"]
    assert runs["shadow_depth:Shadowed"] == 1
    assert runs["lit_objects"] == runs["outline_hulls"] == 8
    render(addon, scene, 16)
    again = addon.last_frame_stats()
    assert again["extracted"] == [] and "shadow_depth:Shadowed" not in again["pass_runs"]  # cached across frames
    assert again["pass_runs"]["lit_objects"] == 16


def test_triangles_and_draws_are_one_images(addon, scene):
    """Finding 10: Last Frame's triangles and draw calls were summed over the samples (a 14-triangle scene
    showed 121 at 8 samples). They are one image's: every pass once (a sample's surfaces, the frame's shadow
    maps, the resolve), the same at 1 and at 8 samples, the sum of the per-pass numbers; all the samples'
    draws (and the accumulation's) are `*_all_samples`."""
    ortho_camera(scene)
    cube(scene, "Box")  # 12 triangles
    floor = cube(scene, "Floor", size=4.0)
    floor.location.z = -2.0
    sun(scene, "Shadowed", (0.5, 0.5, 0.5), (0.5, -0.3, 1.0), shadow=True)
    counts = {}
    for samples in (1, 8):
        scene.shaderdemo.sampling.render_samples = samples
        get_renderer().forget_scene_data()  # the shadow map drawn in both frames
        bpy.ops.render.render(write_still=False, scene=scene.name)
        stats = addon.last_frame_stats()
        counts[samples] = stats["triangles"], stats["draw_calls"]
        assert stats["triangles"] == sum(stats["pass_triangles"].values())
        assert stats["draw_calls"] == sum(stats["pass_draw_calls"].values())
        assert stats["pass_triangles"]["lit_objects"] == 24 and stats["pass_draw_calls"]["lit_objects"] == 2
        runs = stats["pass_runs"]
        assert stats["triangles_all_samples"] >= sum(stats["pass_triangles"][p] * runs[p] for p in runs)
    assert counts[1] == counts[8] == (48, 4)  # the box and the floor, in the surfaces and the shadow map


def test_blur_resolves_once_and_widgets_per_sample(addon, scene):
    edge_scene(scene)
    scene.shaderdemo.blur.enabled = True
    scene.shaderdemo.widgets.in_render = True
    image = render(addon, scene, 8)
    runs = addon.last_frame_stats()["pass_runs"]
    assert runs["blur_horizontal"] == runs["blur_upscale_composite"] == 1
    assert runs["light_widgets"] == 8
    assert np.isfinite(image).all() and image[..., 3].min() == pytest.approx(1.0)


def test_film_transparent_keeps_premultiplied_alpha_exact(addon, scene):
    edge_scene(scene)
    scene.render.film_transparent = True
    image = render(addon, scene, 16)
    alpha = image[..., 3]
    partial = (alpha > 0.0) & (alpha < 1.0)
    assert partial.sum() > 20  # anti-aliased edges
    assert (image[..., :3] <= alpha[..., None] + 1e-7).all()
    square = np.zeros(alpha.shape, bool)  # the white unlit square's side of the frame, away from the ball
    square[:, : SIZE // 2] = True
    for channel in range(3):  # white on transparent: colour is coverage
        assert np.array_equal(image[..., channel][square], alpha[square])


def test_f12_and_animation_render_samples(addon, scene, monkeypatch):
    edge_scene(scene)
    scene.shaderdemo.sampling.render_samples = 8
    expected = addon.render_image(scene, SIZE, SIZE)
    with tempfile.TemporaryDirectory() as folder:
        scene.render.image_settings.file_format = "OPEN_EXR"
        scene.render.image_settings.color_depth = "32"
        scene.render.filepath = str(Path(folder) / "still.exr")
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(write_still=True)
        assert addon.last_frame_stats()["samples"] == 8
        assert addon.last_frame_stats()["sparse_samples"]["full"] is None  # later samples shade the edges
        still = read_exr(folder + "/still.exr")
        assert np.abs(still - expected).max() < 1e-6
        scene.frame_start, scene.frame_end = 1, 2
        scene.render.filepath = str(Path(folder) / "frame_")
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(animation=True)
        for frame in (1, 2):
            frame_image = read_exr(f"{folder}/frame_{frame:04d}.exr")
            assert np.abs(frame_image - expected).max() < 1e-6
        assert addon.last_frame_stats()["samples"] == 8


def read_exr(path):
    image = bpy.data.images.load(path)
    try:
        width, height = image.size
        pixels = np.empty(width * height * 4, np.float32)
        image.pixels.foreach_get(pixels)
        return pixels.reshape(height, width, 4)[::-1]
    finally:
        bpy.data.images.remove(image)


def test_cancel_between_samples_keeps_the_samples_so_far(addon, scene, monkeypatch):
    edge_scene(scene)
    three = render(addon, scene, 3)
    asked = []

    def test_break(_engine):
        asked.append(1)
        return len(asked) >= 3  # the third question, before the fourth sample: stop

    monkeypatch.setattr(engine, "cancel_requested", test_break)  # what RenderEngine.test_break() says
    cancelled = render(addon, scene, 64)
    stats = addon.last_frame_stats()
    assert (stats["samples"], stats["samples_target"], stats["samples_cancelled"]) == (3, 64, True)
    assert np.array_equal(cancelled, three)


@pytest.mark.parametrize("value, used", [(0, 1), (-5, 1), (float("nan"), 8), (float("inf"), 8), (10**9, 1024)])
def test_bad_sample_counts_are_clamped_with_a_warning(addon, scene, value, used):
    del scene.shaderdemo.sampling["render_samples"]  # an ID property of any type, as scripts set it
    scene.shaderdemo.sampling["render_samples"] = value
    report_values = read_frame_values(scene, effects.EFFECTS)
    assert report_values.sampling.render_samples == used
    if used == 1:
        cube(scene)
        ortho_camera(scene)
        scene.render.resolution_x = scene.render.resolution_y = 8
        addon.render_image(scene)
        stats = addon.last_frame_stats()
        assert stats["samples"] == 1
        assert any("render_samples" in w for w in stats["warnings"]), stats["warnings"]


def test_viewport_accumulates_restarts_on_an_edit_and_stops_at_the_count(addon, scene):
    square = edge_scene(scene)
    scene.shaderdemo.sampling.viewport_samples = 4
    viewport = Viewport(scene, SIZE, SIZE)
    try:
        counts, images = [], []
        for _ in range(6):
            images.append(viewport.draw())
            counts.append(addon.last_frame_stats()["samples"])
        assert counts == [1, 2, 3, 4, 4, 4]
        assert viewport.engine.redraws_asked == 3  # asked while short of the count, not after
        assert not np.array_equal(images[0], images[3])  # the edges got smoother
        assert np.array_equal(images[3], images[5])  # stopped: nothing more was added
        assert "lit_objects" not in addon.last_frame_stats()["pass_runs"]
        square.location.x += 0.05  # an edit: the sum starts again
        viewport.draw()
        assert addon.last_frame_stats()["samples"] == 1
        viewport.draw()
        assert addon.last_frame_stats()["samples"] == 2
        scene.shaderdemo.ambient_color = (0.3, 0.3, 0.3)  # a setting
        viewport.draw()
        assert addon.last_frame_stats()["samples"] == 1
        scene.shaderdemo.sampling.viewport_samples = 1  # one sample: every redraw draws it anew
        single = [viewport.draw() for _ in range(2)]
        assert np.array_equal(single[0], single[1]) and addon.last_frame_stats()["pass_runs"]["lit_objects"] == 1
    finally:
        viewport.free()


def test_two_viewports_accumulate_apart(addon, scene):
    edge_scene(scene)
    scene.shaderdemo.sampling.viewport_samples = 3
    views = [Viewport(scene, SIZE, SIZE), Viewport(scene, SIZE // 2, SIZE // 2)]
    try:
        counts = []
        for _ in range(4):
            for view in views:
                view.draw()
                counts.append(addon.last_frame_stats()["samples"])
        assert counts == [1, 1, 2, 2, 3, 3, 3, 3]
    finally:
        for view in views:
            view.free()


def test_a_blurred_frame_with_nothing_in_it(addon, scene):
    """Nothing draws the frame's colour before the blur: the samples sum the background alone."""
    ortho_camera(scene)
    scene.render.resolution_x = scene.render.resolution_y = 16
    scene.shaderdemo.blur.enabled = True
    image = render(addon, scene, 4, 16)
    assert addon.last_frame_stats()["samples"] == 4
    assert np.allclose(image, [0.1, 0.2, 0.3, 1.0], atol=1e-6)

@pytest.fixture
def every_pixel(monkeypatch):
    """Render with every sample shading every pixel (the path before sparse samples)."""
    def shade_all(addon, scene, samples):
        monkeypatch.setattr(sparse_samples, "ENABLED", False)
        try:
            return render(addon, scene, samples)
        finally:
            monkeypatch.setattr(sparse_samples, "ENABLED", True)
    return shade_all


def changed_pixels(image):
    """Pixels whose 5 x 5 neighbourhood changes by more than 0.05 (edges and shading edges)."""
    height, width = image.shape[:2]
    padded = np.pad(image[..., :3], ((2, 2), (2, 2), (0, 0)), mode="edge")
    windows = np.stack([padded[dy:dy + height, dx:dx + width] for dy in range(5) for dx in range(5)])
    return (windows.max(axis=0) - windows.min(axis=0)).max(axis=-1) > 0.05


def test_later_samples_shade_the_edges_and_reuse_the_rest(addon, scene, every_pixel):
    edge_scene(scene)
    sparse = render(addon, scene, 8)
    stats = addon.last_frame_stats()
    assert stats["sparse_samples"]["full"] is None
    assert 0.05 < stats["sparse_samples"]["shaded"] < 0.75, stats["sparse_samples"]
    assert stats["pass_runs"]["lit_objects"] == 8
    full = every_pixel(addon, scene, 8)
    assert addon.last_frame_stats()["sparse_samples"] == {"shaded": 1.0, "full": pytest.approx(
        "sparse samples are off (render/sparse_samples.py: ENABLED)")}
    assert np.isfinite(sparse).all()
    edges = changed_pixels(full)
    assert edges.sum() > 100
    # the edges are the same samples (float16 targets, summed in another order at most)
    assert np.abs(sparse[edges] - full[edges]).max() < 2e-3
    # the rest: the first sample's image read bilinearly, whose error the colour rule bounds (1/8 of the
    # curvature it lets through) in each sample
    assert np.abs(sparse[~edges] - full[~edges]).max() <= SPARSE_COLOR_CURVATURE / 8 + 1e-3


def test_the_edge_error_against_64_samples_stays(addon, scene, every_pixel):
    edge_scene(scene)
    one = render(addon, scene, 1)
    reference = every_pixel(addon, scene, 64)
    edges = changed_pixels(reference)
    error_full = rmse(every_pixel(addon, scene, 8), reference, edges)
    error_sparse = rmse(render(addon, scene, 8), reference, edges)
    assert error_sparse <= error_full * 1.02 + 1e-4, (error_sparse, error_full)
    assert error_sparse <= 0.35 * rmse(one, reference, edges)
    assert rmse(render(addon, scene, 64), reference, edges) < 0.1 * error_full


def test_what_shades_every_pixel_is_named(addon, scene, monkeypatch):
    edge_scene(scene)
    camera = scene.camera
    camera.data.dof.use_dof, camera.data.dof.aperture_fstop = True, 1.0
    render(addon, scene, 4)
    assert "depth of field" in addon.last_frame_stats()["sparse_samples"]["full"]
    camera.data.dof.use_dof = False
    scene.view_layers[0].use_pass_normal = True
    render(addon, scene, 4)
    assert "render passes" in addon.last_frame_stats()["sparse_samples"]["full"]
    scene.view_layers[0].use_pass_normal = False
    scene.shaderdemo.fog.enabled = True  # a post effect drawn per sample over every pixel
    render(addon, scene, 4)
    assert "fog" in addon.last_frame_stats()["sparse_samples"]["full"]
    scene.shaderdemo.fog.enabled = False
    from shaderdemo_addon.render import renderer

    plain = renderer.FramePlan

    def with_reason(**kwargs):  # an effect whose look changes per sample (a soft shadow jittered per sample)
        plan = plain(**kwargs)
        plan.full_samples.append("soft shadows: jittered per sample")
        return plan

    monkeypatch.setattr(renderer, "FramePlan", with_reason)
    render(addon, scene, 4)
    assert addon.last_frame_stats()["sparse_samples"]["full"] == "soft shadows: jittered per sample"
    monkeypatch.setattr(renderer, "FramePlan", plain)
    scene.render.filter_size = 10.0  # 16 samples' jitters up to 5 px apart: more than the reuse reaches
    render(addon, scene, 16)
    assert "film filter" in addon.last_frame_stats()["sparse_samples"]["full"]


def test_the_viewport_reuses_the_first_sample(addon, scene):
    edge_scene(scene)
    scene.shaderdemo.sampling.viewport_samples = 4
    viewport = Viewport(scene, SIZE, SIZE)
    try:
        viewport.draw()
        assert "light_widgets" in addon.last_frame_stats()["sparse_samples"]["full"]  # drawn over every pixel
        scene.shaderdemo.widgets.enabled = False
        shaded = []
        for _ in range(4):
            viewport.draw()
            shaded.append(addon.last_frame_stats()["sparse_samples"])
        assert all(s["full"] is None and s["shaded"] < 0.75 for s in shaded), shaded
    finally:
        viewport.free()
