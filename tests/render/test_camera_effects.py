"""Depth of field and motion blur from the render samples (render/sample_cameras.py, scene/camera.py's
thin lens, scene/motion.py's shutter), through F12 on scenes built as a user builds them.

Depth of field: a step edge 2, 4 and 16 m from a 50 mm camera at f/0.4 focused at 8 m (the issue's
numbers) is as wide (10-90 %) as the thin lens's circle of confusion blurred by the film filter makes it,
within WIDTH_TOLERANCE pixels at 32 samples, and as Cycles' at 1024 samples (CYCLES_WIDTHS, measured by
benchmarks/cycles_camera_effects.py on 5.0.1) within CYCLES_TOLERANCE; the edge at the focus stays as
sharp as without depth of field; a polygonal aperture and the anamorphic ratio, the orthographic lens
(Cycles' semantics: the focus measured from the camera, not from clip start), the focus object (behind
the camera: as far in front), f-stop and focus distance at and near 0 (finite), one sample (a pinhole,
with a warning), the viewport's camera view. Motion blur: a box keyed to move 32 pixels a frame smears
16 pixels with a 0.5-frame shutter, centred where the box is at the shutter's middle (START: +8, CENTER:
0, END: -8) within SMEAR_TOLERANCE; the shutter curve shapes it; a zero shutter, motion blur off, an
object whose own motion blur is off and a scene where nothing moves are the image without motion blur
to the bit; the camera's motion, objects that appear and disappear during the shutter, a moving shadow
caster's map drawn per sample, the wave's phase per sample, deforming meshes named, animation frames.
Depth of field and motion blur off leave every sample's matrices as the anti-aliasing drew them
(tests/render/test_sampling.py holds as it was)."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest

from helpers import camera_effects as ce
from helpers.renders import f12, load_exr, render_to_exr
from helpers.scenes import floor, link, sun
from helpers.viewport import Viewport

from shaderdemo_addon.draw.frame_graph import SampleCamera
from shaderdemo_addon.effects.sampling import jittered, sample_offsets
from shaderdemo_addon.effects.sampling.camera_samples import (disk_points, lens_points, polygon_points,
                                                              shutter_uniforms, thin_lens)
from shaderdemo_addon.render.sample_cameras import FrameSamples, sample_view
from shaderdemo_addon.scene.camera import Lens
from shaderdemo_addon.scene.motion import TransformBatch, TransformSteps, decompose, shutter_table

SIZE = 96
SAMPLES = 32
FSTOP, FOCUS = 0.4, 8.0
WIDTH_TOLERANCE = 0.35  # px, 10-90 % width against the thin lens's (32 samples; measured |error| <= 0.2)
CYCLES_WIDTHS = {2.0: 4.48, 4.0: 2.22, 16.0: 1.68}  # Cycles 1024 samples, 96 px (benchmarks/cycles_camera_effects.py)
CYCLES_TOLERANCE = 0.4  # px
SPEED, SHUTTER, BOX = 32.0, 0.5, 8
SMEAR_TOLERANCE = {"centroid": 0.5, "length": 1.0}  # px, at 32 samples (measured: 0.05 and 0.05)


def f12_image(scene, tmp_path, name="frame"):
    return render_to_exr(scene, tmp_path / f"{name}.exr", as_active=True)


def edge_width(scene, tmp_path, name="edge"):
    return ce.width_10_90(ce.edge_profile(f12_image(scene, tmp_path, name)))


# Depth of field ---------------------------------------------------------------------------------------

@pytest.mark.parametrize("depth", sorted(CYCLES_WIDTHS))
def test_an_out_of_focus_edge_blurs_by_the_circle_of_confusion(addon, scene, tmp_path, depth):
    ce.edge_scene(scene, SIZE, depth, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    width = edge_width(scene, tmp_path)
    coc = ce.coc_pixels(depth, FSTOP, FOCUS, SIZE)
    expected = ce.width_10_90(ce.reference_profile(coc, SIZE))
    assert abs(width - expected) <= WIDTH_TOLERANCE, (depth, coc, width, expected)
    assert abs(width - CYCLES_WIDTHS[depth]) <= CYCLES_TOLERANCE, (width, CYCLES_WIDTHS[depth])
    effects = addon.last_frame_stats()["camera_effects"]
    assert effects["depth_of_field"] and effects["aperture_radius"] == pytest.approx(0.05 / (2 * FSTOP))
    assert effects["focus_distance"] == pytest.approx(FOCUS)


def test_the_edge_at_the_focus_stays_sharp(addon, scene, tmp_path):
    camera = ce.edge_scene(scene, SIZE, FOCUS, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    focused = f12_image(scene, tmp_path, "focused")
    camera.data.dof.use_dof = False
    pinhole = f12_image(scene, tmp_path, "pinhole")
    assert abs(ce.width_10_90(ce.edge_profile(focused)) - ce.width_10_90(ce.edge_profile(pinhole))) < 0.05
    assert np.abs(focused - pinhole).max() < 0.02  # the focus plane does not move on the image


def test_depth_of_field_off_leaves_the_samples_as_they_were(addon, scene, tmp_path):
    """Off, whatever its other settings, the image is the one without depth of field, to the bit; and a
    sample's matrices are the jittered camera's, computed as the anti-aliasing always computed them."""
    camera = ce.edge_scene(scene, SIZE, 4.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = 8
    camera.data.dof.use_dof = False
    plain = f12_image(scene, tmp_path, "plain")
    camera.data.dof.aperture_fstop, camera.data.dof.focus_distance, camera.data.dof.aperture_blades = 0.01, 0.1, 6
    assert np.array_equal(f12_image(scene, tmp_path, "settings"), plain)
    assert not addon.last_frame_stats()["camera_effects"]["depth_of_field"]
    view = np.eye(4)
    view[2, 3] = -5.0
    projection = np.array([[2.0, 0, 0.1, 0], [0, 2.0, 0, 0], [0, 0, -1.01, -0.1], [0, 0, -1.0, 0]])
    snapshot = type("Snapshot", (), {})()
    snapshot.camera = type("Camera", (), {"view": view, "projection": projection, "view_projection": projection @ view,
                                          "is_orthographic": False, "position": np.zeros(3),
                                          "towards_viewer": np.array([0.0, 0.0, 1.0]), "lens": None})()
    for index, offset in enumerate(sample_offsets(0, 4, 1.5)):
        sample = sample_view(FrameSamples(4), snapshot, index, offset, 64, 48).camera
        old = SampleCamera(index, 4, view, jittered(projection, offset, 64, 48),
                           jittered(projection @ view, offset, 64, 48), projection, projection @ view,
                           (float(offset[0]), float(offset[1])))
        for name in ("view", "projection", "view_projection", "camera_projection", "camera_view_projection"):
            assert np.array_equal(getattr(sample, name), getattr(old, name)), name
        assert sample.offset == old.offset and sample.time is None and sample.lens == (0.0, 0.0)


def test_a_polygonal_aperture_and_the_anamorphic_ratio(addon, scene, tmp_path):
    """Blades make the aperture a polygon inside the round one (same points mapped, area kept); the
    ratio squeezes it horizontally: a vertical edge's blur is that of a radius divided by the ratio."""
    disk = disk_points(0, 4096, 4096)
    assert np.all(np.hypot(*disk.T) <= 1.0) and np.allclose(disk.mean(axis=0), 0.0, atol=0.01)
    hexagon = polygon_points(disk, 6, 0.3)
    angle = np.arctan2(hexagon[:, 1], hexagon[:, 0]) - 0.3
    side = np.cos(angle - np.round(angle / (math.pi / 3)) * (math.pi / 3)) * np.hypot(*hexagon.T)
    assert side.max() <= math.cos(math.pi / 6) + 1e-9  # within the sides' apothem
    assert side.max() > 0.98 * math.cos(math.pi / 6)  # and reaching them
    # uniform: as many points in the inner hexagon of half the size as a quarter of all
    assert np.mean(side <= 0.5 * math.cos(math.pi / 6)) == pytest.approx(0.25, abs=0.02)
    squeezed = lens_points(0, 64, 64, Lens(radius=2.0, focus=1.0, ratio=2.0))
    assert np.abs(squeezed[:, 0]).max() <= 1.0 + 1e-9 and np.abs(squeezed[:, 1]).max() > 1.8
    camera = ce.edge_scene(scene, SIZE, 2.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    camera.data.dof.aperture_ratio = 2.0
    coc = ce.coc_pixels(2.0, FSTOP, FOCUS, SIZE) / 2.0
    assert abs(edge_width(scene, tmp_path, "ratio") - ce.width_10_90(ce.reference_profile(coc, SIZE))) <= WIDTH_TOLERANCE
    camera.data.dof.aperture_ratio, camera.data.dof.aperture_blades = 1.0, 5
    round_width = ce.width_10_90(ce.reference_profile(2.0 * coc, SIZE))
    blades = edge_width(scene, tmp_path, "blades")
    assert 0.8 * round_width < blades < round_width + WIDTH_TOLERANCE  # a pentagon is narrower than its circle


def test_an_orthographic_lens_focuses_from_the_camera(addon, scene, tmp_path):
    """Cycles (5.0): a ray leaves the lens point on the camera plane towards the focus point, so the focus
    plane is focus_distance from the camera whatever clip_start is; radius 1 / (2 f-stop) scene units."""
    scene.render.resolution_x = scene.render.resolution_y = 64
    data = bpy.data.cameras.new("Ortho")
    data.type, data.ortho_scale, data.clip_start = "ORTHO", 2.0, 2.0
    data.dof.use_dof, data.dof.aperture_fstop, data.dof.focus_distance = True, 2.0, 10.0
    camera = link(scene, "Ortho", data)
    camera.location = (0.0, 0.0, 10.0)
    scene.camera = camera
    ce.quad(scene, "Half", 0.0, 10.0, -10.0, 10.0, 0.0)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    sharp = edge_width(scene, tmp_path, "sharp")
    data.dof.use_dof = False
    assert abs(sharp - edge_width(scene, tmp_path, "pinhole")) < 0.05
    data.dof.use_dof = True
    data.dof.focus_distance = 8.0  # the plane 10 away: blur 0.25 x |1 - 10 / 8| = 1/16 unit = 2 pixels
    blurred = edge_width(scene, tmp_path, "blurred")
    assert abs(blurred - ce.width_10_90(ce.reference_profile(2.0, 64))) <= WIDTH_TOLERANCE, blurred


def test_a_focus_object_in_front_and_behind_the_camera(addon, scene, tmp_path):
    camera = ce.edge_scene(scene, SIZE, 4.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = 8
    by_distance = f12_image(scene, tmp_path, "distance")
    target = link(scene, "Target", None)
    camera.data.dof.focus_object = target
    camera.data.dof.focus_distance = 1.0  # not used with a focus object
    for z in (-FOCUS, FOCUS):  # in front of the camera (it looks down -Z), then behind it
        target.location = (3.0, -2.0, z)  # off the axis: only the distance along it counts
        assert np.abs(f12_image(scene, tmp_path, f"object{z}") - by_distance).max() < 1e-5
        assert addon.last_frame_stats()["camera_effects"]["focus_distance"] == pytest.approx(FOCUS)


@pytest.mark.parametrize("fstop, focus", [(0.0, 8.0), (1e-4, 8.0), (0.4, 0.0), (0.4, 1e-7), (0.0, 0.0)])
def test_a_huge_aperture_and_a_focus_at_zero_stay_finite(addon, scene, tmp_path, fstop, focus):
    ce.edge_scene(scene, 48, 4.0, fstop, focus)
    scene.shaderdemo.sampling.render_samples = 4
    image = f12_image(scene, tmp_path)
    assert np.isfinite(image).all() and image.min() >= 0.0
    assert addon.last_frame_stats()["invalid_values"] == []  # legal values, clamped as Cycles does


def test_bad_lens_values_fall_back_with_a_warning(addon, scene, tmp_path):
    camera = ce.edge_scene(scene, 48, 4.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = 4
    camera.data.dof.aperture_fstop = float("nan")  # Blender's setter lets NaN through
    image = f12_image(scene, tmp_path)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all()
    assert any("aperture_fstop" in w and "2.8" in w for w in stats["warnings"]), stats["warnings"]


def test_one_sample_is_a_pinhole_with_a_warning(addon, scene, tmp_path):
    camera = ce.edge_scene(scene, 48, 2.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.render_samples = 1
    with_dof = f12_image(scene, tmp_path, "dof")
    assert any("depth of field needs more than 1 sample" in w for w in addon.last_frame_stats()["warnings"])
    camera.data.dof.use_dof = False
    assert np.array_equal(with_dof, f12_image(scene, tmp_path, "pinhole"))


def test_the_viewport_shows_depth_of_field_through_the_camera_only(addon, scene):
    ce.edge_scene(scene, 64, 2.0, FSTOP, FOCUS)
    scene.shaderdemo.sampling.viewport_samples = 16
    widths = {}
    for perspective in ("CAMERA", "PERSP"):
        view = Viewport(scene, 64, 64, perspective=perspective)
        try:
            for _ in range(16):
                image = view.draw()
            widths[perspective] = ce.width_10_90(ce.edge_profile(image))
        finally:
            view.free()
    coc = ce.coc_pixels(2.0, FSTOP, FOCUS, 64)
    assert abs(widths["CAMERA"] - ce.width_10_90(ce.reference_profile(coc, 64))) <= WIDTH_TOLERANCE + 0.2
    assert widths["PERSP"] < 1.5  # a free view has no lens


def test_the_thin_lens_keeps_the_focus_plane_and_moves_the_eye():
    view = np.eye(4)
    projection = np.array([[2.0, 0, 0, 0], [0, 2.0, 0, 0], [0, 0, -1.001, -0.02], [0, 0, -1.0, 0]])
    moved, sheared = thin_lens(view, projection, 5.0, (0.3, -0.2))
    for point, shift in (((0.7, 0.4, -5.0), 0.0), ((0.7, 0.4, -2.5), 1.0)):
        before = projection @ view @ np.array([*point, 1.0])
        after = sheared @ moved @ np.array([*point, 1.0])
        # at the focus: the same place; at half the distance: moved by the lens offset / depth in tangent units
        expected = before[:2] / before[3] + shift * 2.0 * np.array([0.3, -0.2]) * (1 / 2.5 - 1 / 5.0) * -1.0
        assert np.allclose(after[:2] / after[3], expected, atol=1e-12)
        assert after[2] / after[3] == pytest.approx(before[2] / before[3], abs=1e-12)
    assert np.allclose(np.linalg.inv(moved)[:3, 3], [0.3, -0.2, 0.0])


# Motion blur ------------------------------------------------------------------------------------------

@pytest.mark.parametrize("position, centre", [("START", 8.0), ("CENTER", 0.0), ("END", -8.0)])
def test_a_moving_box_smears_by_the_shutter(addon, scene, tmp_path, position, centre):
    ce.moving_box_scene(scene, SIZE, SPEED, BOX, shutter=SHUTTER, position=position)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    middle, variance, _ = ce.smear(f12_image(scene, tmp_path))
    assert middle == pytest.approx(centre, abs=SMEAR_TOLERANCE["centroid"])
    assert ce.smear_length(variance, BOX) == pytest.approx(SPEED * SHUTTER, abs=SMEAR_TOLERANCE["length"])
    effects = addon.last_frame_stats()["camera_effects"]
    assert effects["motion_blur"] and effects["moving_objects"] == 1 and effects["motion_steps"] == 3


def test_the_shutter_curve_shapes_the_smear(addon, scene, tmp_path):
    """A triangular curve exposes the middle most: the times' variance halves (1/24 of the shutter
    squared), so the length measured as a flat shutter's is 1/sqrt(2) of it."""
    ce.moving_box_scene(scene, SIZE, SPEED, BOX, shutter=SHUTTER)
    curve = scene.render.motion_blur_shutter_curve
    points = curve.curves[0].points
    while len(points) > 2:
        points.remove(points[1])
    points[0].location, points[1].location = (0.0, 0.0), (1.0, 0.0)
    points.new(0.5, 1.0)
    for point in points:
        point.handle_type = "VECTOR"
    curve.update()
    scene.shaderdemo.sampling.render_samples = 64
    middle, variance, _ = ce.smear(f12_image(scene, tmp_path))
    assert middle == pytest.approx(0.0, abs=0.5)
    assert ce.smear_length(variance, BOX) == pytest.approx(SPEED * SHUTTER / math.sqrt(2.0), abs=1.0)
    table = shutter_table(1.0 - np.abs(np.linspace(-1.0, 1.0, 256)))
    assert table[128] == pytest.approx(0.5, abs=0.01) and table[32] == pytest.approx(0.25, abs=0.01)
    assert shutter_table(np.ones(256)) is None and shutter_table(np.zeros(256)) is None


def test_no_motion_blur_is_the_still_image_to_the_bit(addon, scene, tmp_path):
    """Off, a zero shutter, an object whose own motion blur is off, one sample (with a warning) and a
    scene where nothing moves all give the image of the box standing where it is at the frame."""
    _camera, box, _ = ce.moving_box_scene(scene, SIZE, SPEED, BOX, shutter=SHUTTER)
    scene.shaderdemo.sampling.render_samples = 8
    scene.render.use_motion_blur = False
    off = f12_image(scene, tmp_path, "off")
    scene.render.use_motion_blur, scene.render.motion_blur_shutter = True, 0.0
    assert np.array_equal(f12_image(scene, tmp_path, "zero"), off)
    scene.render.motion_blur_shutter = SHUTTER
    box.cycles.use_motion_blur = False
    assert np.array_equal(f12_image(scene, tmp_path, "object_off"), off)
    box.cycles.use_motion_blur = True
    box.animation_data_clear()  # still, at the same place: motion blur on, nothing moves
    assert np.array_equal(f12_image(scene, tmp_path, "still"), off)
    assert not addon.last_frame_stats()["camera_effects"]["motion_blur"]
    scene.shaderdemo.sampling.render_samples = 1
    one = f12_image(scene, tmp_path, "one")
    scene.render.use_motion_blur = False
    assert np.array_equal(one, f12_image(scene, tmp_path, "one_off"))


def test_one_sample_warns_that_motion_blur_needs_more(addon, scene, tmp_path):
    ce.moving_box_scene(scene, 48, SPEED, BOX, shutter=SHUTTER)
    scene.shaderdemo.sampling.render_samples = 1
    f12_image(scene, tmp_path)
    assert any("motion blur needs more than 1 sample" in w for w in addon.last_frame_stats()["warnings"])


def test_a_moving_camera_smears_the_still_scene_the_other_way(addon, scene, tmp_path):
    camera, box, _ = ce.moving_box_scene(scene, SIZE, SPEED, BOX, shutter=SHUTTER, position="START")
    box.animation_data_clear()
    box.location.x = 0.0
    for frame, x in ((0, -2 * SPEED), (4, 2 * SPEED)):
        camera.location.x = x
        camera.keyframe_insert("location", index=0, frame=frame)
    for curve in ce._fcurves(camera):
        for point in curve.keyframe_points:
            point.interpolation = "LINEAR"
    scene.frame_set(2)
    scene.shaderdemo.sampling.render_samples = SAMPLES
    middle, variance, _ = ce.smear(f12_image(scene, tmp_path))
    assert middle == pytest.approx(-8.0, abs=SMEAR_TOLERANCE["centroid"])
    assert ce.smear_length(variance, BOX) == pytest.approx(SPEED * SHUTTER, abs=SMEAR_TOLERANCE["length"])
    assert addon.last_frame_stats()["camera_effects"]["camera_moves"]


def test_objects_that_appear_and_disappear_during_the_shutter(addon, scene, tmp_path):
    """Drawn are the objects there at the frame; one that is hidden at a time of the shutter keeps its
    frame's transform there (Cycles), one that appears after the frame is not drawn."""
    _camera, box, _ = ce.moving_box_scene(scene, SIZE, SPEED, BOX, shutter=2.0, position="START")
    late = ce.quad(scene, "Late", -40.0, -30.0, -10.0, 10.0, 0.0)
    for ob, hidden_at_frame in ((box, False), (late, True)):
        ob.hide_render = not hidden_at_frame
        ob.keyframe_insert("hide_render", frame=3)
        ob.hide_render = hidden_at_frame  # (a scene not on screen: its frame_set leaves the original as set)
        ob.keyframe_insert("hide_render", frame=2)
    scene.frame_set(2)
    scene.shaderdemo.sampling.render_samples = 16
    image = f12_image(scene, tmp_path)
    assert np.isfinite(image).all()
    assert np.allclose(image[SIZE // 2, 10:16, 0], image[SIZE // 2, 0, 0])  # "Late" (x -40..-30) is not drawn
    _middle, _variance, area = ce.smear(image)
    assert area == pytest.approx(BOX, rel=0.05)  # the box is drawn in every sample


def test_a_moving_shadow_caster_is_drawn_into_its_map_per_sample(addon, scene, tmp_path):
    _camera, box, _ = ce.moving_box_scene(scene, 64, 16.0, BOX, shutter=SHUTTER)
    box.shaderdemo.shading_model = "LIT"
    ground = floor(scene, half=40.0)
    ground.location.z = -2.0
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, 0.2, 1.0), shadow=True)
    scene.shaderdemo.sampling.render_samples = 8
    image = f12_image(scene, tmp_path, "moving")
    runs = addon.last_frame_stats()["pass_runs"]
    assert runs["shadow_depth:Key"] == 8 and np.isfinite(image).all()
    scene.render.use_motion_blur = False
    f12_image(scene, tmp_path, "still")
    assert addon.last_frame_stats()["pass_runs"].get("shadow_depth:Key", 0) <= 1  # once, or the cached map


def test_the_wave_moves_at_each_samples_time(addon, scene, tmp_path):
    _camera, box, _ = ce.moving_box_scene(scene, 64, 0.0, BOX, shutter=SHUTTER)
    box.animation_data_clear()
    plane = ce.quad(scene, "Water", -30.0, 30.0, -30.0, 30.0, -1.0)
    plane.shaderdemo.shading_model = "LIT"
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, 0.2, 1.0))
    plane.shaderdemo.wave.enabled, plane.shaderdemo.wave.height, plane.shaderdemo.wave.length = True, 2.0, 20.0
    plane.shaderdemo.wave.speed = 6.0
    plane.modifiers.new("Subdivide", "SUBSURF").levels = 4
    scene.shaderdemo.sampling.render_samples = 8
    blurred = f12_image(scene, tmp_path, "blurred")
    assert addon.last_frame_stats()["camera_effects"]["timed_objects"] == 1
    scene.render.use_motion_blur = False
    still = f12_image(scene, tmp_path, "still")
    assert np.abs(blurred - still).max() > 0.01 and np.isfinite(blurred).all()


def test_a_deforming_mesh_is_named(addon, scene, tmp_path):
    _camera, box, _ = ce.moving_box_scene(scene, 48, SPEED, BOX, shutter=SHUTTER)
    box.shape_key_add(name="Basis")
    key = box.shape_key_add(name="Wide")
    key.data[0].co.x -= 4.0
    for frame, value in ((0, 0.0), (4, 1.0)):
        key.value = value
        key.keyframe_insert("value", frame=frame)
    scene.frame_set(2)
    scene.shaderdemo.sampling.render_samples = 4
    f12_image(scene, tmp_path)
    stats = addon.last_frame_stats()
    assert box.name in stats["camera_effects"]["deforming"]
    assert any(box.name in w and "shape" in w for w in stats["warnings"]), stats["warnings"]


def test_animation_frames_are_blurred_where_each_frame_is(addon, scene, tmp_path):
    ce.moving_box_scene(scene, SIZE, SPEED / 4, BOX, shutter=1.0, frame=2)
    scene.shaderdemo.sampling.render_samples = 16
    scene.frame_start, scene.frame_end = 1, 3
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    scene.render.filepath = str(tmp_path / "frame_")
    f12(scene, scene.view_layers[0], animation=True)
    for frame in (1, 2, 3):
        middle, variance, _ = ce.smear(load_exr(tmp_path / f"frame_{frame:04d}.exr"))
        assert middle == pytest.approx(SPEED / 4 * (frame - 2), abs=SMEAR_TOLERANCE["centroid"]), frame
        assert ce.smear_length(variance, BOX) == pytest.approx(SPEED / 4, abs=SMEAR_TOLERANCE["length"]), frame
    assert scene.frame_current == 2  # the sub-frames leave the scene where it was


def test_transforms_between_evaluated_times():
    """Decomposed as Cycles does: translation and scale linear, rotation by slerp (a quarter turn's middle
    is an eighth turn, its length kept); a mirrored matrix round-trips; the shutter's strata are spread."""
    def turn(angle, x=0.0, scale=1.0):
        m = np.eye(4)
        m[:2, :2] = [[math.cos(angle), -math.sin(angle)], [math.sin(angle), math.cos(angle)]]
        m[:3, :3] *= scale
        m[0, 3] = x
        return m

    steps = TransformSteps.of([turn(0.0, 0.0, 1.0), turn(math.pi / 2, 4.0, 3.0), turn(math.pi, 8.0, 1.0)])
    assert np.allclose(steps.at(0.25), turn(math.pi / 4, 2.0, 2.0), atol=1e-12)
    assert np.allclose(steps.at(1.0), turn(math.pi, 8.0, 1.0), atol=1e-12)
    mirrored = turn(0.7, 1.0, 2.0) @ np.diag([-1.0, 1.0, 1.0, 1.0])
    translation, rotation, scale = decompose(mirrored)
    rebuilt = TransformSteps(translation[None].repeat(2, 0), rotation[None].repeat(2, 0), scale[None].repeat(2, 0))
    assert np.allclose(rebuilt.at(0.5), mirrored, atol=1e-12)
    times = shutter_uniforms(0, 32, 32)
    assert sorted(times) == pytest.approx((np.arange(32) + 0.5) / 32)
    assert np.ptp(times[:8]) > 0.8  # the first samples already span the shutter
    batch = TransformBatch.of([steps, TransformSteps.of([turn(0.0), turn(0.1, 1.0), turn(0.2, 2.0)])])
    for fraction in (0.0, 0.1, 0.25, 0.6, 1.0):
        assert np.allclose(batch.at(fraction)[0], steps.at(fraction), atol=1e-12)
