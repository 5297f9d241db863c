"""Sun cascade bands: a pixel in the band at a cascade's far end reads the next cascade with the
probability of its place in the band, dithered and turned each render sample, so the samples average
to the blend of the two cascades with one lookup a pixel (docs/manual.md, Sun cascades). Seen through
the pass inspector's cascade view, which tints each pixel by the cascade its shadow is read from."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers.exr import read_passes
from helpers.renders import f12, multilayer_exr
from helpers.scenes import floor, link, sun

from scripts import shadow_truth
from shaderdemo_addon.draw.frame_data import pack_frame_data, with_view_projection
from shaderdemo_addon.effects.sampling import sample_turn
from shaderdemo_addon.scene.camera import CameraView

WIDTH, HEIGHT = 160, 120
CAMERA = np.array([0.0, -6.0, 2.5])
RED, GREEN = np.array([1.0, 0.25, 0.2]), np.array([0.25, 0.9, 0.25])  # cascades 0 and 1 (shadow_cascade_tint)


def banded_floor(scene):
    """A 60-unit floor under a sun, a perspective camera looking along it, 4 cascades with wide bands,
    the inspector on the cascade view."""
    floor(scene, half=30.0, name="BandFloor")
    sun(scene, "BandSun", (1.0, 1.0, 1.0), (-0.5, 0.3, 0.8), strength=1.0, shadow=True)
    camera = link(scene, "BandCamera", bpy.data.cameras.new("BandCamera"))
    camera.location, camera.rotation_euler = CAMERA, (math.radians(72.0), 0.0, 0.0)
    scene.camera = camera
    props = scene.shaderdemo
    props.shadows.cascade_count, props.shadows.cascade_blend = 4, 0.5
    props.inspector.stage = "SHADOW_CASCADES"
    return camera


def first_band(camera, cascades):
    """(mask, t) over the image (row 0 at the top, as render_image's): the floor's pixels in cascade 0's
    band and their place across it (0 at its start, 1 at cascade 1's split), from the pixels' view
    distances in float64."""
    origins, directions = shadow_truth.camera_rays(bpy.context.evaluated_depsgraph_get(), camera, WIDTH, HEIGHT)
    with np.errstate(divide="ignore", invalid="ignore"):
        along = -origins[..., 2] / directions[..., 2]
    hit = origins + directions * along[..., None]
    distance = (hit - CAMERA) @ -np.array(camera.matrix_world)[:3, 2]
    start, end = cascades[0]["to"] - cascades[0]["blend"], cascades[0]["to"]
    t = (distance - start) / (end - start)
    mask = (along > 0) & (t > 0.02) & (t < 0.98)  # not at the band's ends, where a jitter crosses them
    return mask, t


def share_of_next(image):
    """Per pixel, the share of cascade 1 (green) in a red-green tint of any brightness."""
    rgb = image[..., :3]
    basis = np.stack([RED, GREEN], axis=1)  # rgb = g (1 - s) RED + g s GREEN: solve for (g (1 - s), g s)
    weights = np.linalg.lstsq(basis, rgb.reshape(-1, 3).T, rcond=None)[0].T.reshape(*rgb.shape[:2], 2)
    return weights[..., 1] / np.maximum(weights.sum(axis=-1), 1e-9)


def test_a_band_is_dithered_between_two_cascades_and_its_samples_average_to_the_blend(addon, scene):
    """One sample: each band pixel reads one cascade, cascade 1 for a share of the band's pixels equal
    to their mean place across it (measured within 0.03). The inspector shows one sample; how the
    samples turn the dither is the next test's."""
    camera = banded_floor(scene)
    scene.shaderdemo.sampling.render_samples = 1
    one = addon.render_image(scene, WIDTH, HEIGHT)
    cascades = addon.last_frame_stats()["shadow_maps"][0]["cascades"]
    assert len(cascades) == 4 and cascades[0]["blend"] > 0
    band, t = first_band(camera, cascades)
    assert band.sum() > 500
    chosen = share_of_next(one)[band]
    assert np.isfinite(one).all()
    assert np.mean(np.minimum(np.abs(chosen), np.abs(chosen - 1.0)) < 0.05) > 0.97  # one cascade or the other
    assert abs(np.mean(chosen) - np.mean(t[band])) < 0.03, (np.mean(chosen), np.mean(t[band]))


def test_each_sample_turns_the_dither_so_any_run_of_samples_spreads_its_thresholds():
    """The frame block a sample draws with carries its turn (ambient.w, which the band's dither adds to
    the pixel's threshold); any n consecutive samples' turns put at most 2 in each of n equal bins, so a
    band pixel reads cascade 1 in a share of n samples within 2 / n of its place in the band."""
    raw = pack_frame_data(CameraView(view=np.eye(4), projection=np.eye(4), position=np.zeros(3), width=4, height=4),
                          (0.1, 0.2, 0.3), [], [], True)
    frame = np.frombuffer(raw, np.float32)
    assert frame[20:24].tolist() == pytest.approx([0.1, 0.2, 0.3, 0.0])
    for index in (1, 5, 12):
        block = np.frombuffer(with_view_projection(raw, np.eye(4), None, sample_turn(index)), np.float32)
        assert block[23] == pytest.approx(sample_turn(index)) and block[20:23].tolist() == pytest.approx([0.1, 0.2, 0.3])
    for n in (4, 8, 16, 64):
        for first in (0, 1, 7, 100):
            turns = np.array([sample_turn(k) for k in range(first, first + n)])
            assert np.bincount((turns * n).astype(int), minlength=n).max() <= 2
            for place in np.linspace(0.0, 1.0, 21):  # the share reading the next cascade, any pixel's threshold
                for threshold in (0.0, 0.37, 0.91):
                    assert abs(np.mean(np.mod(threshold + turns, 1.0) < place) - place) <= 2.0 / n


def test_every_render_path_draws_the_same_bands(addon, scene, tmp_path):
    """An F12 into a multilayer EXR of two view layers, then an animation render of two frames, in one
    process: every layer of every frame is render_image's frame, the inspector's dithered band at one
    sample and the final image at 8 samples (each path turns its samples alike)."""
    banded_floor(scene)
    scene.view_layers.new("Second")
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = WIDTH, HEIGHT, 100
    scene.frame_start, scene.frame_end = 1, 2
    for stage, samples in (("SHADOW_CASCADES", 1), ("FINAL", 8)):
        scene.shaderdemo.inspector.stage, scene.shaderdemo.sampling.render_samples = stage, samples
        expected = addon.render_image(scene, WIDTH, HEIGHT)[..., :3]
        multilayer_exr(scene, tmp_path / f"{stage}.exr")
        f12(scene, scene.view_layers[0], write_still=True)
        frames = [read_passes(tmp_path / f"{stage}.exr")]
        multilayer_exr(scene, tmp_path / f"{stage}_")
        f12(scene, scene.view_layers[0], animation=True)
        frames += [read_passes(tmp_path / f"{stage}_{n:04d}.exr") for n in (1, 2)]
        for channels in frames:
            for layer in (scene.view_layers[0].name, "Second"):
                assert np.abs(channels[layer, "Combined"][..., :3] - expected).max() <= 1e-6, (stage, layer)
