"""Positions from the depth target (glsl/lib/depth_lib.glsl: view_depth, view_position, world_position,
bound by draw/depth_reconstruction.py: bind_depth) and the sample a pass is drawn for (ctx.sample).

- The GPU against the float64 mirror (view_position_reference, world_position_reference) on depths
  given to it (0, 1, random), at border pixels and past them, for perspective and orthographic cameras
  with lens shift and jittered projections, and a clip range so wide (1e-5 to 1e6) that the far plane
  rounds away in float32: every value finite, within a float32 bound relative to the distance.
- Through the real render path (render_image, and one F12 of 8 samples with write_still): a probe
  pass in the frame reconstructs the scene depth of known geometry (a plane facing the camera at a
  known distance, three tilted planes 5 to 53 away) against the analytic ray-plane intersections, for
  perspective and orthographic cameras with lens shift; background pixels are finite (the far plane's
  points).
- Over the 8-sample F12 the probe pass sees sample indices 0..7 of 8 (0..3 of 4 in a 4-sample viewport
  frame), each with its jittered projection (the Halton offsets of effects/sampling) and the camera's
  own, and its reconstruction matches that sample's geometry (the camera's own projection would be
  off by a fraction of a pixel); the Position and Depth passes of the same F12 are those of sample
  0's jittered projection; FRAME/RESOLVE-stage passes see index 0 and the un-jittered camera.

Tolerances (eps = 2^-24, d the view depth, n / f the clip start / end, |p| + |eye| the sizes of the
point in the view and of the camera's position, which bound float32's rounding):
- GPU vs mirror on the same window depth: eps (8 (|p| + |eye|) + 2 d^2 / n) perspective, eps (8 (|p| +
  |eye|) + 2 (f + n)) orthographic: relative to the distance, the perspective error grows as d / n,
  since near the far plane the view depth's denominator -(ndc + P22) is a difference of nearly equal
  numbers and P22's float32 rounding is what is left of it.
- GPU vs analytic geometry: the depth term four times that (the rasteriser's float32 depth) plus the
  view position's change over 1/256 pixel (the rasteriser snaps vertices to sub-pixel positions, which
  moves a tilted plane).
Measured on llvmpipe (5.0.1): at most 0.3 of these bounds; on planes 5 to 53 from the camera (clip 0.1
to 100) up to 2.2e-3 (4.2e-5 of the distance, at 50: the depth target's own resolution there).
"""

from __future__ import annotations

import types

import bmesh
import bpy
import gpu
import numpy as np
import pytest
from helpers.exr import layer_passes
from helpers.renders import f12, multilayer_exr
from helpers.scenes import link
from mathutils import Matrix, Vector

from shaderdemo_addon import effects
from shaderdemo_addon.blender.demos import add_mesh
from shaderdemo_addon.blender.render_api import evaluated_depsgraph
from shaderdemo_addon.draw.depth_reconstruction import (bind_depth, depth_block, view_depth_reference,
                                                        view_position_reference, world_position_reference)
from shaderdemo_addon.draw.frame_graph import (FRAME, RESOLVE, SCENE_DEPTH, FrameContext, RenderPass, SampleCamera,
                                               TargetSpec, framebuffer, read_pixels)
from shaderdemo_addon.draw.fullscreen import draw_fullscreen_into, fullscreen_shader_info
from shaderdemo_addon.draw.shader_bindings import resync_shader_bindings
from shaderdemo_addon.draw.shaders import compile_shader
from shaderdemo_addon.effects.base import Effect
from shaderdemo_addon.effects.sampling import jittered, sample_offsets
from shaderdemo_addon.render.renderer import get_renderer
from shaderdemo_addon.scene.camera import camera_view_from_object

WIDTH, HEIGHT = 64, 48
EPS = 2.0 ** -24
SIZE_FACTOR, DEPTH_FACTOR = 8.0, 2.0  # GPU vs mirror (the module's docstring)
GEOMETRY_FACTOR = 4.0  # GPU vs geometry: the depth term that many times more (the rasteriser's depth)
SNAP = 1.0 / 256.0  # GPU vs geometry on tilted planes: the depth change over this many pixels


def probe_info():
    return fullscreen_shader_info("depth_probe_frag.glsl", ("depth_texture",), (("VEC2", "pixel_shift"),),
                                  uniform_blocks=(depth_block(),), outputs=("out_view", "out_world"))


# --- the probe as a pass of the frame: a test-only effect after every other ---------------------------

PROBE_VIEW, PROBE_WORLD = "depth_probe_view", "depth_probe_world"
RECORDS: list[dict] = []  # one per run of the probe pass: the sample it saw and what it reconstructed


def _probe_pass(ctx) -> None:
    def bind(shader):
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        shader.uniform_float("pixel_shift", (0.0, 0.0))
        return bind_depth(shader, ctx)

    fb = framebuffer(ctx, (PROBE_VIEW, PROBE_WORLD))
    draw_fullscreen_into(fb, ctx.textures[PROBE_VIEW], ctx.shaders.get("depth_probe", probe_info),
                         ctx.resources.fullscreen_batch, bind)
    RECORDS.append({"stage": "sample", "sample": ctx.sample, "view": read_pixels(ctx.textures[PROBE_VIEW]).copy(),
                    "world": read_pixels(ctx.textures[PROBE_WORLD]).copy()})


def _record_only(stage: str):
    return lambda ctx: RECORDS.append({"stage": stage, "sample": ctx.sample})


PROBE_MODULE = types.SimpleNamespace(
    TARGETS={PROBE_VIEW: TargetSpec("RGBA32F", clear=False), PROBE_WORLD: TargetSpec("RGBA32F", clear=False)},
    passes=lambda snapshot, plan, graph: [
        RenderPass("depth_probe_frame", _record_only("frame"), writes=(PROBE_WORLD,), stage=FRAME),
        RenderPass("depth_probe", _probe_pass, writes=(PROBE_VIEW, PROBE_WORLD), reads=(SCENE_DEPTH,)),
        RenderPass("depth_probe_resolve", _record_only("resolve"), writes=(PROBE_VIEW,), stage=RESOLVE)])


@pytest.fixture
def probe(addon, monkeypatch):
    """The probe effect in the registry for one test; RECORDS emptied before and after."""
    RECORDS.clear()
    monkeypatch.setattr(effects, "EFFECTS", (*effects.EFFECTS, Effect("depth_probe", "Depth Probe", PROBE_MODULE)))
    yield RECORDS
    RECORDS.clear()


@pytest.fixture(autouse=True)
def small(scene):
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT


# --- cameras and geometry -----------------------------------------------------------------------------

def look_at(ob, target) -> None:
    direction = Vector(target) - ob.location
    ob.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def camera(scene, kind: str, clip=(0.1, 100.0), location=(1.5, -6.0, 3.5), target=(0.2, 0.3, 0.0),
           shift=(0.12, -0.07)):
    data = bpy.data.cameras.new("DepthCamera")
    data.type = kind
    data.lens, data.sensor_width, data.sensor_fit = 35.0, 36.0, "AUTO"
    data.ortho_scale = 6.0
    data.shift_x, data.shift_y = shift
    data.clip_start, data.clip_end = clip
    ob = link(scene, "DepthCamera", data)
    ob.location = location
    look_at(ob, target)
    scene.camera = ob
    scene.view_layers[0].update()  # matrix_world, which the layouts and the analytic rays read
    return ob


class Plane:
    """A square one-face plane: its world centre, unit normal, in-plane axes and half size."""

    def __init__(self, scene, name, size, location, rotation):
        ob = add_mesh(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=size / 2),
                      (0.8, 0.8, 0.8, 1.0), False)
        ob.location, ob.rotation_euler = location, rotation
        rotation_matrix = np.array(ob.rotation_euler.to_matrix(), dtype=np.float64)
        self.centre = np.array(location, dtype=np.float64)
        self.u, self.v, self.normal = rotation_matrix[:, 0], rotation_matrix[:, 1], rotation_matrix[:, 2]
        self.half = size / 2


def layout(scene, name: str, camera_ob) -> list[Plane]:
    """'facing': a plane square to the camera's axis 7.3 in front of it; 'tilted': two planes at angles
    to it, one in front of the other, and a far one 40 along the axis that covers the image's right
    side, with background around them."""
    eye = np.array(camera_ob.matrix_world.translation)
    rotation = camera_ob.matrix_world.to_3x3()
    axis, right = -np.array(rotation.col[2]), np.array(rotation.col[0])
    if name == "facing":
        return [Plane(scene, "Facing", 3.0, eye + 7.3 * axis, camera_ob.rotation_euler)]
    far_rotation = (rotation @ Matrix.Rotation(0.3, 3, "Y")).to_euler()
    return [Plane(scene, "Front", 2.6, (0.3, 0.2, 0.9), (0.5, -0.3, 0.2)),
            Plane(scene, "Back", 5.5, (-0.4, 0.6, -0.6), (-0.25, 0.35, 0.6)),
            Plane(scene, "Far", 30.0, eye + 40.0 * axis + 16.0 * right, far_rotation)]


def analytic(camera_ob, planes: list[Plane], offset=(0.0, 0.0)) -> dict:
    """Per pixel (rows bottom-up, as the GPU stores them) the nearest plane's point in the view and the
    world along the pixel centre's ray (the image moved by `offset` pixels, as a jittered sample's),
    whether the ray hits a plane well inside it ('covered'), misses all well outside ('background'),
    and the view position's change over one pixel there."""
    data = camera_ob.data
    to_world = np.array(camera_ob.matrix_world, dtype=np.float64)
    px, py = np.meshgrid(np.arange(WIDTH) + 0.5 - offset[0], np.arange(HEIGHT) + 0.5 - offset[1])

    def rays(px, py):
        ndc_x, ndc_y = px / WIDTH * 2.0 - 1.0, py / HEIGHT * 2.0 - 1.0
        half_w = data.sensor_width / 2.0 / data.lens if data.type == "PERSP" else data.ortho_scale / 2.0
        full = 2.0 * half_w  # shift is in units of the frame's larger side (the width here)
        x = ndc_x * half_w + data.shift_x * full
        y = ndc_y * half_w * HEIGHT / WIDTH + data.shift_y * full
        if data.type == "PERSP":
            return np.zeros(px.shape + (3,)), np.stack([x, y, -np.ones_like(x)], axis=-1)
        return np.stack([x, y, np.zeros_like(x)], axis=-1), np.broadcast_to([0.0, 0.0, -1.0], px.shape + (3,))

    def hits(px, py):
        origin_view, direction_view = rays(px, py)
        origin = origin_view @ to_world[:3, :3].T + to_world[:3, 3]
        direction = direction_view @ to_world[:3, :3].T
        best = np.full(px.shape, np.inf)
        point = np.zeros(px.shape + (3,))
        edge = np.zeros(px.shape, bool)
        for plane in planes:
            facing = direction @ plane.normal
            t = ((plane.centre - origin) @ plane.normal) / facing
            hit = origin + t[..., None] * direction
            local = np.abs(np.stack([(hit - plane.centre) @ plane.u, (hit - plane.centre) @ plane.v], -1)).max(-1)
            pixel = np.linalg.norm(direction, axis=-1) * (t if data.type == "PERSP" else 1.0) * 2.0 * (
                data.sensor_width / 2.0 / data.lens if data.type == "PERSP" else data.ortho_scale / 2.0) / WIDTH
            margin = 2.0 * pixel / np.maximum(np.abs(facing) / np.linalg.norm(direction, axis=-1), 0.05)
            inside = (local < plane.half - margin) & (t > 0)
            edge |= (np.abs(local - plane.half) <= margin) & (t > 0)
            nearer = inside & (t < best)
            best = np.where(nearer, t, best)
            point = np.where(nearer[..., None], hit, point)
        return point, np.isfinite(best), edge

    world, covered, edge = hits(px, py)
    view_matrix = np.linalg.inv(to_world)
    view = world @ view_matrix[:3, :3].T + view_matrix[:3, 3]
    step = []  # the view position's change over one pixel in x and in y (where both neighbours hit)
    for dx, dy in ((1.0, 0.0), (0.0, 1.0)):
        other, other_covered, _ = hits(px + dx, py + dy)
        other_view = other @ view_matrix[:3, :3].T + view_matrix[:3, 3]
        step.append(np.where(other_covered, np.linalg.norm(other_view - view, axis=-1), 0.0))
    return {"view": view, "world": world, "covered": covered & ~edge, "background": ~covered & ~edge,
            "pixel_step": np.maximum(*step)}


def pixel_centres() -> np.ndarray:
    return np.stack(np.meshgrid(np.arange(WIDTH) + 0.5, np.arange(HEIGHT) + 0.5), axis=-1)


def float32_bound(view: np.ndarray, projection, eye, ortho: bool, size_factor: float = SIZE_FACTOR,
                  depth_factor: float = DEPTH_FACTOR) -> np.ndarray:
    """The float32 bound of the module's docstring for view-space points `view`: eps (size_factor (|p| +
    |eye|) + depth_factor d^2 / n), or depth_factor (f + n) for an orthographic camera."""
    depth = -view[..., 2]
    near = view_depth_reference(0.0, projection)
    far = view_depth_reference(1.0, projection)
    size = np.linalg.norm(view, axis=-1) + np.linalg.norm(eye)
    depth_term = (far + near) if ortho else depth * depth / near
    return EPS * (size_factor * size + depth_factor * depth_term)


def geometry_bound(truth: dict, projection, eye, ortho: bool) -> np.ndarray:
    """The GPU against the analytic geometry `truth` (analytic()): the float32 bound with the depth
    term GEOMETRY_FACTOR times larger, and the view position's change over SNAP pixels."""
    return float32_bound(truth["view"], projection, eye, ortho, depth_factor=GEOMETRY_FACTOR * DEPTH_FACTOR) + \
        truth["pixel_step"] * SNAP


def assert_within(kind: str, error: np.ndarray, bound: np.ndarray, distance: np.ndarray) -> None:
    """error <= bound everywhere; prints (pytest -s) the largest error, of the view distance and of the bound."""
    ratio = float(np.max(error / bound)) if error.size else 0.0
    relative = float(np.max(error / np.maximum(distance, 1e-30))) if error.size else 0.0
    print(f"{kind}: max error {float(error.max()) if error.size else 0.0:.3g}, {relative:.3g} of the distance, "
          f"{ratio:.3f} of the bound")
    assert ratio <= 1.0, (kind, ratio)


def camera_view(scene, cam):
    """The camera's view as a frame of the scene sees it (scene/camera.py)."""
    depsgraph = evaluated_depsgraph(scene)
    return camera_view_from_object(depsgraph, cam.evaluated_get(depsgraph), WIDTH, HEIGHT)


def check_reconstruction(record: dict, cam, planes: list[Plane], offset) -> dict:
    """One probe run against the mirror (every pixel) and the analytic geometry (covered pixels)."""
    sample = record["sample"]
    ortho = cam.data.type == "ORTHO"
    gpu_view, window_depth, gpu_world = record["view"][..., :3], record["view"][..., 3], record["world"][..., :3]
    assert np.isfinite(record["view"]).all() and np.isfinite(record["world"]).all()
    truth = analytic(cam, planes, offset)
    assert 0.05 < truth["covered"].mean() and truth["background"].any()
    assert (window_depth[truth["covered"]] < 1.0).all() and (window_depth[truth["background"]] == 1.0).all()
    eye = sample.view_to_world[:3, 3]
    mirror_view = view_position_reference(pixel_centres(), window_depth, sample.projection, (WIDTH, HEIGHT))
    mirror_world = world_position_reference(pixel_centres(), window_depth, sample.projection, sample.view,
                                            (WIDTH, HEIGHT))
    bound = float32_bound(mirror_view, sample.projection, eye, ortho)
    distance = np.linalg.norm(mirror_view, axis=-1)
    assert_within("view vs mirror", np.linalg.norm(gpu_view - mirror_view, axis=-1), bound, distance)
    assert_within("world vs mirror", np.linalg.norm(gpu_world - mirror_world, axis=-1), bound, distance)
    covered = truth["covered"]
    analytic_bound = geometry_bound(truth, sample.projection, eye, ortho)
    distance = np.linalg.norm(truth["view"], axis=-1)[covered]
    print(f"covered pixels {distance.min():.3g} to {distance.max():.3g} from the camera")
    assert_within("view vs geometry", np.linalg.norm(gpu_view - truth["view"], axis=-1)[covered],
                  analytic_bound[covered], distance)
    assert_within("world vs geometry", np.linalg.norm(gpu_world - truth["world"], axis=-1)[covered],
                  analytic_bound[covered], distance)
    far = view_depth_reference(1.0, sample.projection)
    assert np.allclose(-gpu_view[truth["background"]][:, 2], far, rtol=1e-5)  # the far plane's points
    return {"truth": truth, "bound": analytic_bound}


@pytest.fixture(scope="module")
def probe_shader(addon):
    """The probe compiled once for the module (whose teardown frees it while the GPU context exists)."""
    yield compile_shader(probe_info())


SYNTHETIC = {"perspective": ("PERSP", (0.1, 100.0)), "orthographic": ("ORTHO", (0.1, 100.0)),
             "wide clip range": ("PERSP", (1e-5, 1e6))}
# pixel centres; the first texel's corner at 0 and the last one's at the size (the border); past it
SHIFTS = ((0.0, 0.0), (-0.5, -0.5), (0.5, 0.5), (-3.0, 2.5))


def given_depths(projection) -> np.ndarray:
    """(HEIGHT, WIDTH) float32 window depths: 0 and 1, just below 1, those of view depths across the clip
    range, and random ones."""
    rng = np.random.default_rng(7)
    depths = rng.random((HEIGHT, WIDTH)).astype(np.float32)
    near, far = view_depth_reference(0.0, projection), view_depth_reference(1.0, projection)
    wanted = np.geomspace(near, far, WIDTH)
    clip = projection @ np.stack([np.zeros_like(wanted), np.zeros_like(wanted), -wanted, np.ones_like(wanted)])
    depths[0] = np.clip((clip[2] / clip[3] + 1.0) / 2.0, 0.0, 1.0)
    depths[1, :] = 0.0
    depths[2, :] = 1.0
    depths[3, :] = np.float32(1.0) - np.arange(WIDTH, dtype=np.float32) * np.float32(2.0 ** -24)
    depths[:, 0], depths[:, -1] = 1.0, 0.0  # the border columns
    return depths


@pytest.mark.parametrize("jitter", [(0.0, 0.0), (0.37, -0.21)], ids=["camera", "jittered"])
@pytest.mark.parametrize("case", list(SYNTHETIC))
def test_gpu_matches_the_mirror_on_given_depths(scene, probe_shader, case, jitter):
    kind, clip = SYNTHETIC[case]
    cam = camera(scene, kind, clip)
    view = camera_view(scene, cam)
    projection = jittered(view.projection, jitter, WIDTH, HEIGHT)
    sample = SampleCamera(3, 8, view.view, projection, projection @ view.view, view.projection, view.view_projection,
                          jitter)
    ctx = FrameContext(None, None, None, WIDTH, HEIGHT, sample=sample)
    depths = given_depths(projection)
    depth_texture = gpu.types.GPUTexture((WIDTH, HEIGHT), format="R32F",
                                         data=gpu.types.Buffer("FLOAT", WIDTH * HEIGHT, depths.ravel().tolist()))
    targets = [gpu.types.GPUTexture((WIDTH, HEIGHT), format="RGBA32F") for _ in range(2)]
    resync_shader_bindings()
    near = view_depth_reference(0.0, projection)
    for shift in SHIFTS:
        def bind(shader, shift=shift):
            shader.uniform_sampler("depth_texture", depth_texture)
            shader.uniform_float("pixel_shift", shift)
            return bind_depth(shader, ctx)

        draw_fullscreen_into(gpu.types.GPUFrameBuffer(color_slots=targets), targets[0], probe_shader,
                             get_renderer().fullscreen_batch(), bind)
        out_view, out_world = (read_pixels(t) for t in targets)
        assert np.isfinite(out_view).all() and np.isfinite(out_world).all()
        assert np.array_equal(out_view[..., 3], depths)  # the probe read what was given
        pixels = pixel_centres() + np.asarray(shift)
        mirror_view = view_position_reference(pixels, depths, projection, (WIDTH, HEIGHT))
        mirror_world = world_position_reference(pixels, depths, projection, view.view, (WIDTH, HEIGHT))
        depth = -mirror_view[..., 2]
        assert (near * (1 - 1e-6) <= out_world[..., 3]).all() and (out_world[..., 3] <= depth.max() * (1 + 1e-6)).all()
        bound = float32_bound(mirror_view, projection, view.position, kind == "ORTHO")
        distance = np.linalg.norm(mirror_view, axis=-1)
        assert_within(f"given depths, {case}: view", np.linalg.norm(out_view[..., :3] - mirror_view, axis=-1), bound,
                      distance)
        assert_within(f"given depths, {case}: world", np.linalg.norm(out_world[..., :3] - mirror_world, axis=-1),
                      bound, distance)
        assert_within(f"given depths, {case}: view depth", np.abs(out_world[..., 3] - depth), bound, distance)
        if case != "wide clip range":  # there the far plane rounds away in float32: only finite and in range
            assert np.allclose(-out_view[2, 1:-1, 2], view_depth_reference(1.0, projection), rtol=1e-5)
            assert np.allclose(-out_view[1, 1:-1, 2], near, rtol=1e-5)


@pytest.mark.parametrize("layout_name", ["facing", "tilted"])
@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
def test_positions_of_known_geometry_through_render_image(addon, scene, probe, kind, layout_name):
    cam = camera(scene, kind)
    planes = layout(scene, layout_name, cam)
    addon.render_image(scene)
    [record] = [r for r in probe if r["stage"] == "sample"]
    sample, view = record["sample"], camera_view(scene, cam)
    assert (sample.index, sample.count, sample.jittered) == (0, 1, False)
    assert np.allclose(sample.projection, view.projection, rtol=0.0, atol=1e-12)
    assert np.allclose(sample.view, view.view, rtol=0.0, atol=1e-12)
    check_reconstruction(record, cam, planes, (0.0, 0.0))
    if layout_name == "facing":  # every covered pixel 7.3 in front of the camera
        covered = record["view"][..., 3] < 1.0
        depth = record["world"][..., 3][covered]
        assert np.all(np.abs(depth - 7.3) <= geometry_bound(
            {"view": record["view"][..., :3][covered], "pixel_step": 0.0}, sample.projection, view.position,
            kind == "ORTHO"))


@pytest.mark.parametrize("kind", ["PERSP", "ORTHO"])
def test_each_sample_of_an_f12_reconstructs_with_its_own_projection(scene, probe, tmp_path, kind):
    scene.shaderdemo.sampling.render_samples = 8
    cam = camera(scene, kind)
    planes = layout(scene, "tilted", cam)
    view_layer = scene.view_layers[0]
    view_layer.use_pass_z = view_layer.use_pass_position = True
    multilayer_exr(scene, tmp_path / "samples.exr")
    f12(scene, view_layer, write_still=True)
    view = camera_view(scene, cam)
    offsets = sample_offsets(0, 8, scene.render.filter_size)
    runs = [r for r in probe if r["stage"] == "sample"]
    assert [(r["sample"].index, r["sample"].count) for r in runs] == [(i, 8) for i in range(8)]
    for record, offset in zip(runs, offsets):
        sample = record["sample"]
        assert sample.jittered and np.allclose(sample.offset, offset, rtol=0.0, atol=1e-12)
        assert np.allclose(sample.projection, jittered(view.projection, offset, WIDTH, HEIGHT), rtol=0.0, atol=1e-12)
        assert np.allclose(sample.view_projection, jittered(view.view_projection, offset, WIDTH, HEIGHT),
                           rtol=0.0, atol=1e-12)
        assert np.allclose(sample.camera_projection, view.projection, rtol=0.0, atol=1e-12)
        assert np.allclose(sample.camera_view_projection, view.view_projection, rtol=0.0, atol=1e-12)
        checked = check_reconstruction(record, cam, planes, offset)
        unjittered = analytic(cam, planes)  # what the camera's own projection would have given
        both = checked["truth"]["covered"] & unjittered["covered"]
        off = np.linalg.norm(record["view"][..., :3] - unjittered["view"], axis=-1)[both]
        assert np.median(off / checked["bound"][both]) > 10.0
    for stage in ("frame", "resolve"):  # once each, for every sample: the camera's own projection
        [record] = [r for r in probe if r["stage"] == stage]
        assert (record["sample"].index, record["sample"].count, record["sample"].jittered) == (0, 8, False)
        assert np.allclose(record["sample"].projection, view.projection, rtol=0.0, atol=1e-12)
    # The Depth and Position passes are the first sample's, drawn with its jittered projection
    passes = layer_passes(tmp_path / "samples.exr", "ViewLayer")
    truth = analytic(cam, planes, offsets[0])
    bound = geometry_bound(truth, runs[0]["sample"].projection, view.position, kind == "ORTHO")
    covered = truth["covered"]
    depth, position = passes["Depth"][::-1, :, 0], passes["Position"][::-1]  # EXR rows top-down
    distance = np.linalg.norm(truth["view"], axis=-1)[covered]
    assert_within("Depth pass vs geometry", np.abs(depth + truth["view"][..., 2])[covered], bound[covered], distance)
    assert_within("Position pass vs geometry", np.linalg.norm(position - truth["world"], axis=-1)[covered],
                  bound[covered], distance)
    assert (depth[truth["background"]] == 1e10).all()


def test_a_viewport_frame_of_several_samples_tells_each_pass_its_sample(addon, scene, probe):
    scene.shaderdemo.sampling.viewport_samples = 4
    cam = camera(scene, "PERSP")
    planes = layout(scene, "tilted", cam)
    addon.render_image(scene, viewport=True)
    runs = [r for r in probe if r["stage"] == "sample"]
    assert [(r["sample"].index, r["sample"].count) for r in runs] == [(i, 4) for i in range(4)]
    for record, offset in zip(runs, sample_offsets(0, 4, scene.render.filter_size)):
        check_reconstruction(record, cam, planes, offset)
