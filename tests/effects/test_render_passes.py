"""Render passes through F12 (bpy.ops.render.render(write_still=True)) into a multilayer EXR, against
analytic values: Depth of planes at known distances (orthographic and perspective, 1e-4 relative),
Position, world Normal of known faces, Mist from the World's settings, Object and Material Index,
Emit, Env, Shadow and Shadow_<light>; light groups adding up to Combined (and equal to a render with
only their lights where the shading is linear); several samples average what Combined averages and
keep the first sample's depth and indices; passes we do not make listed once, never an error; an
animation's every frame, several view layers, stereo views and a border each hold their passes;
first-sample passes drawn once (what a frame runs for none: tests/effects/test_pass_cost.py)."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers.exr import layer_passes
from helpers.scenes import cube, link, material, ortho_camera, ortho_pixel_centres, sun
from helpers.renders import f12, multilayer_exr

from shaderdemo_addon.blender.demos import add_mesh

SIZE = 64


@pytest.fixture(autouse=True)
def small(scene):
    scene.render.resolution_x = scene.render.resolution_y = SIZE


def render_passes(scene, tmp_path, name="passes.exr", **flags) -> tuple[dict, dict]:
    """F12 of `scene` with the view layer's pass flags set: ({pass: pixels}, the frame's stats)."""
    from shaderdemo_addon.render.renderer import last_frame_stats

    view_layer = scene.view_layers[0]
    for flag, value in flags.items():
        owner = view_layer.shaderdemo if hasattr(view_layer.shaderdemo, flag) else view_layer
        setattr(owner, flag, value)
    multilayer_exr(scene, tmp_path / name)
    f12(scene, view_layer, write_still=True)
    return layer_passes(tmp_path / name, view_layer.name), last_frame_stats()


def plane(scene, name, size, z, color=(0.8, 0.8, 0.8, 1.0)):
    import bmesh

    ob = add_mesh(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=size / 2),
                  color, False)
    ob.location.z = z
    return ob


def perspective_camera(scene, lens=50.0, z=10.0):
    data = bpy.data.cameras.new("PerspCamera")
    data.lens, data.sensor_width, data.sensor_fit = lens, 36.0, "HORIZONTAL"
    camera = link(scene, "PerspCamera", data)
    camera.location = (0.0, 0.0, z)
    scene.camera = camera
    return camera


def perspective_rays(width, height, lens=50.0, sensor=36.0) -> tuple[np.ndarray, np.ndarray]:
    """Per pixel centre (row 0 at the top), x and y of the view ray at unit depth for perspective_camera."""
    half = sensor / 2.0 / lens
    xs = ((np.arange(width) + 0.5) / width * 2 - 1) * half
    ys = (1 - (np.arange(height) + 0.5) / height * 2) * half * height / width
    return np.meshgrid(xs, ys)


@pytest.mark.parametrize("kind", ["ORTHO", "PERSP"])
def test_depth_and_position_of_a_plane_at_a_known_distance(addon, scene, tmp_path, kind):
    scene.render.resolution_x, scene.render.resolution_y = SIZE, 48
    if kind == "ORTHO":
        ortho_camera(scene, 4.0, location=(0.0, 0.0, 10.0))
    else:
        perspective_camera(scene)
    plane(scene, "Near", 2.0, 2.7)  # 7.3 in front of the camera, in the middle
    plane(scene, "Far", 400.0, -30.0)  # 40 away, everywhere else
    passes, stats = render_passes(scene, tmp_path, use_pass_z=True, use_pass_position=True)
    assert stats["render_passes"] == ["Depth", "Position"]
    depth, position = passes["Depth"][..., 0], passes["Position"]
    near = np.abs(depth - 7.3) < 0.5
    assert 0.05 < near.mean() < 0.9
    assert np.allclose(depth[near], 7.3, rtol=1e-4) and np.allclose(depth[~near], 40.0, rtol=1e-4)
    assert np.allclose(position[near][:, 2], 2.7, atol=1e-4 * 7.3)
    assert np.allclose(position[~near][:, 2], -30.0, atol=1e-4 * 40.0)
    if kind == "ORTHO":
        x, y = ortho_pixel_centres(SIZE, 48, 4.0)
        expected = np.stack([x, y], axis=-1)
        assert np.allclose(position[..., :2], expected, atol=1e-4)
    else:
        x, y = perspective_rays(SIZE, 48)
        distance = np.where(near, 7.3, 40.0)
        assert np.allclose(position[..., 0], x * distance, atol=1e-4 * 40.0)
        assert np.allclose(position[..., 1], y * distance, atol=1e-4 * 40.0)


def test_depth_where_nothing_is_drawn_is_1e10(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    cube(scene, "Box", size=1.0)
    passes, _ = render_passes(scene, tmp_path, use_pass_z=True)
    depth = passes["Depth"][..., 0]
    assert (depth == 1e10).mean() > 0.5 and np.allclose(depth[depth < 1e9], 9.5, rtol=1e-4)


@pytest.mark.parametrize("falloff", ["LINEAR", "QUADRATIC", "INVERSE_QUADRATIC"])
def test_mist_from_the_worlds_settings(addon, scene, tmp_path, falloff):
    perspective_camera(scene)
    plane(scene, "Ground", 400.0, -10.0)  # 20 along the axis; further off it
    scene.world = bpy.data.worlds.new("MistWorld")
    mist = scene.world.mist_settings
    mist.start, mist.depth, mist.falloff = 12.0, 15.0, falloff
    passes, _ = render_passes(scene, tmp_path, use_pass_mist=True)
    x, y = perspective_rays(SIZE, SIZE)
    distance = 20.0 * np.sqrt(1.0 + x * x + y * y)  # from the camera, as Cycles and EEVEE measure it
    t = np.clip((distance - 12.0) / 15.0, 0.0, 1.0)
    expected = t ** {"LINEAR": 1.0, "QUADRATIC": 2.0, "INVERSE_QUADRATIC": 0.5}[falloff]
    assert np.allclose(passes["Mist"][..., 0], expected, atol=1e-4)


def test_world_normals_of_known_faces(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    box = cube(scene, "Box", size=1.5)
    box.rotation_euler = (0.6, 0.4, 0.3)
    passes, _ = render_passes(scene, tmp_path, use_pass_normal=True)
    normal = passes["Normal"]
    rotation = np.array(box.rotation_euler.to_matrix())
    faces = np.concatenate([rotation.T, -rotation.T])  # the cube's six face normals in the world
    covered = np.linalg.norm(normal, axis=-1) > 0.5
    nearest = (normal[covered] @ faces.T).argmax(axis=1)
    assert np.allclose(normal[covered], faces[nearest], atol=1e-3)
    seen = {int(i) for i in np.unique(nearest)}
    assert len(seen) == 3 and all(faces[i][2] > 0 for i in seen)  # the three faces towards the camera (+Z)
    assert np.all(normal[~covered] == 0.0)


def test_object_and_material_index(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    left, right = cube(scene, "Left", size=1.0), cube(scene, "Right", size=1.0)
    left.location.x, right.location.x = -1.0, 1.0
    left.pass_index, right.pass_index = 3, 5
    left.active_material.pass_index = 2
    right.data.materials[0] = material("Nine", (0.2, 0.8, 0.2, 1.0))
    right.active_material.pass_index = 9
    passes, _ = render_passes(scene, tmp_path, use_pass_object_index=True, use_pass_material_index=True)
    objects, materials = passes["IndexOB"][..., 0], passes["IndexMA"][..., 0]
    half = SIZE // 2
    assert set(np.unique(objects[:, :half])) == {0.0, 3.0} and set(np.unique(objects[:, half:])) == {0.0, 5.0}
    assert np.array_equal(materials, np.select([objects == 3, objects == 5], [2.0, 9.0], 0.0))


def test_several_samples_average_what_combined_does_and_keep_the_first_depth_and_indices(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    box = cube(scene, "Box", size=1.5)
    box.rotation_euler = (0.0, 0.0, 0.4)  # slanted edges: many partly covered pixels
    box.pass_index = 4
    scene.shaderdemo.sampling.render_samples = 8
    passes, stats = render_passes(scene, tmp_path, use_pass_z=True, use_pass_normal=True,
                                  use_pass_object_index=True, use_pass_environment=True)
    assert stats["samples"] == 8
    depth, index, normal = passes["Depth"][..., 0], passes["IndexOB"][..., 0], passes["Normal"][..., 2]
    assert set(np.unique(index)) == {0.0, 4.0}  # one sample's index: never a mix across the edge
    assert np.all((np.abs(depth - 9.25) < 1e-3) | (depth == 1e10))
    assert np.array_equal(index == 4.0, depth < 1e9)  # the same sample
    partial = (normal > 0.02) & (normal < 0.98)  # the top face's normal +Z, averaged with the background's 0
    assert partial.sum() > 20
    environment = passes["Env"][..., 0]
    assert np.allclose(normal + environment / 0.1, 1.0, atol=1e-3)  # coverage and its complement (Env: 0.1 red)


def test_emission_and_environment(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    floor = cube(scene, "Floor", size=1.0)
    floor.scale = (1.5, 1.5, 0.05)
    lamp = cube(scene, "Lamp", size=0.6)
    lamp.location = (0.5, 0.5, 1.0)
    glow = material("Glow", (0.1, 0.1, 0.1, 1.0))
    if glow.node_tree is None:  # 4.x: a new material has no nodes until asked
        glow.use_nodes = True
    principled = glow.node_tree.nodes["Principled BSDF"]
    principled.inputs["Emission Color"].default_value = (1.0, 0.5, 0.25, 1.0)
    principled.inputs["Emission Strength"].default_value = 2.0
    lamp.data.materials[0] = glow
    scene.render.film_transparent = True
    passes, stats = render_passes(scene, tmp_path, use_pass_emit=True, use_pass_environment=True)
    assert stats["render_passes"] == ["Env", "Emit"]
    emit, environment = passes["Emit"], passes["Env"]
    lamp_pixels = np.abs(emit[..., 0] - 2.0) < 1e-3
    assert lamp_pixels.sum() > 50 and np.allclose(emit[lamp_pixels], [2.0, 1.0, 0.5], atol=2e-3)
    assert np.all(emit[~lamp_pixels] < 1e-3)
    background = passes["Combined"][..., 3] == 0.0  # a transparent film: Env still holds the World's colour
    assert background.mean() > 0.3 and np.allclose(environment[background], [0.1, 0.2, 0.3], atol=1e-3)
    assert np.all(environment[passes["Combined"][..., 3] == 1.0] == 0.0)


def test_a_shadow_on_the_floor(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    floor = cube(scene, "Floor", size=1.0)
    floor.scale = (3.0, 3.0, 0.05)
    floor.location.z = -1.0
    blocker = plane(scene, "Blocker", 1.0, 1.0)
    blocker.hide_render = False
    blocker.visible_camera = False  # casts its shadow, not seen
    light = sun(scene, "Sun", (1.0, 1.0, 1.0), (0.0, 0.0, 1.0), 1.0, shadow=True)
    passes, _ = render_passes(scene, tmp_path, use_pass_shadow=True, use_pass_shadow_factors=True)
    x, y = ortho_pixel_centres(SIZE, SIZE, 4.0)
    inside, outside = np.maximum(np.abs(x), np.abs(y)) < 0.35, (np.maximum(np.abs(x), np.abs(y)) > 0.65) & \
        (np.maximum(np.abs(x), np.abs(y)) < 1.4)
    shadow, factor = passes["Shadow"][..., 0], passes[f"Shadow_{light.name}"][..., 0]
    assert np.all(shadow[inside] < 0.02) and np.allclose(shadow[outside], 1.0, atol=1e-3)
    assert np.allclose(factor[inside | outside], shadow[inside | outside], atol=2e-3)


def set_world_color(world, rgb) -> None:
    """The World's colour (5.0: a new World has a Background node, whose colour is what is read)."""
    world.color = rgb
    if world.node_tree is not None:
        world.node_tree.nodes["Background"].inputs["Color"].default_value = (*rgb, 1.0)


def light_group_scene(scene, cel: bool = False):
    """Two lit boxes and a cel sphere (when `cel`), a key sun and a fill spot in group 'key', a rim sun
    in 'rim', the World (ambient) in 'world': every light in a group."""
    from helpers.scenes import sphere
    from shaderdemo_addon.blender.demos import add_spot

    scene.shaderdemo.light_units = "BLENDER"
    scene.shaderdemo.use_background_override = False  # the World's colour: the background is its group's
    scene.world = bpy.data.worlds.new("GroupWorld")
    set_world_color(scene.world, (0.05, 0.04, 0.03))
    ortho_camera(scene, 5.0, location=(0.0, -6.0, 6.0), rotation=(math.radians(45), 0.0, 0.0))
    floor = cube(scene, "Floor", size=1.0)
    floor.scale = (4.0, 4.0, 0.05)
    box = cube(scene, "Box", size=1.0)
    box.location = (-1.0, 0.0, 0.5)
    if cel:
        ball = sphere(scene, "Ball", segments=24, rings=12)
        ball.location = (1.0, 0.0, 1.0)
        ball.shaderdemo.shading_model = "CEL"
    view_layer = scene.view_layers[0]
    for name in ("key", "rim", "world"):
        view_layer.lightgroups.add(name=name)
    key = sun(scene, "Key", (1.0, 0.9, 0.8), (0.4, -0.5, 1.0), 2.0)
    rim = sun(scene, "Rim", (0.3, 0.4, 1.0), (-0.6, 0.8, 0.3), 1.5)
    fill = add_spot(scene, "Fill", (2.0, -2.5, 3.0), (0.0, 0.0, 0.0), power=300.0)
    key.lightgroup, fill.lightgroup, rim.lightgroup, scene.world.lightgroup = "key", "key", "rim", "world"
    return key, rim, fill


GROUPS = ("Combined_key", "Combined_rim", "Combined_world")


@pytest.mark.parametrize("samples", [1, 8])
def test_light_groups_add_up_to_combined(addon, scene, tmp_path, samples):
    light_group_scene(scene, cel=True)
    scene.shaderdemo.sampling.render_samples = samples
    passes, stats = render_passes(scene, tmp_path)
    assert set(GROUPS) <= set(stats["render_passes"])
    total = sum(passes[name] for name in GROUPS)
    assert np.abs(total - passes["Combined"][..., :3]).max() < 1e-3
    assert all(passes[name].max() > 0.02 for name in GROUPS)


def test_a_light_group_is_the_image_lit_by_its_lights_alone(addon, scene, tmp_path):
    """Where the shading is linear in the light (lit surfaces, Blender's units), a group's pass is the
    render with only its lights."""
    _key, rim, _fill = light_group_scene(scene)
    passes, _ = render_passes(scene, tmp_path, "groups.exr")
    rim.hide_render = True
    set_world_color(scene.world, (0.0, 0.0, 0.0))
    alone, _ = render_passes(scene, tmp_path, "alone.exr")
    assert np.abs(passes["Combined_key"] - alone["Combined"][..., :3]).max() < 1e-3
    assert np.abs(passes["Combined_key"] - passes["Combined"][..., :3]).max() > 0.05


def test_the_saturated_original_units_still_add_up(addon, scene, tmp_path):
    """Original units clamp the light to [0, 1]: the groups share the clamped colour, and still add up."""
    light_group_scene(scene)
    scene.shaderdemo.light_units = "ORIGINAL"
    passes, _ = render_passes(scene, tmp_path)
    total = sum(passes[name] for name in GROUPS)
    assert np.abs(total - passes["Combined"][..., :3]).max() < 1e-3


def test_passes_we_do_not_make_are_listed_once(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    cube(scene, "Box", size=1.0)
    passes, stats = render_passes(scene, tmp_path, use_pass_ambient_occlusion=True, use_pass_vector=True,
                                  use_pass_z=True)
    assert stats["unsupported_passes"] == ["Vector", "AO"]
    assert [w for w in stats["warnings"] if "does not make" in w] == [
        "render passes Shader Demo does not make (left out of the Render Result): Vector, AO"]
    assert set(passes) == {"Combined", "Depth"}


def test_an_animation_writes_the_passes_of_every_frame_and_layer(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    box = cube(scene, "Box", size=1.0)
    box.location.z = 0.0
    box.keyframe_insert("location", frame=1)
    box.location.z = 2.0
    box.keyframe_insert("location", frame=2)
    first_layer = scene.view_layers[0]
    first_layer.use_pass_z = True
    second = scene.view_layers.new("Normals")
    second.use_pass_normal = True
    multilayer_exr(scene, tmp_path / "frame_")
    scene.frame_start, scene.frame_end = 1, 2
    f12(scene, first_layer, animation=True)
    frames = [tmp_path / f"frame_{n:04d}.exr" for n in (1, 2)]
    depths = [layer_passes(path, first_layer.name)["Depth"][SIZE // 2, SIZE // 2, 0] for path in frames]
    assert np.allclose(depths, [9.5, 7.5], rtol=1e-4)
    for path in frames:
        normals = layer_passes(path, "Normals")
        assert "Depth" not in normals and np.allclose(normals["Normal"][SIZE // 2, SIZE // 2], [0, 0, 1], atol=1e-3)



def test_each_stereo_view_has_its_own_passes(addon, scene, tmp_path):
    from helpers.stereo import stereo_scene

    stereo_scene(scene, "PARALLEL")
    scene.view_layers[0].use_pass_z = True
    multilayer_exr(scene, tmp_path / "stereo.exr")
    scene.render.image_settings.views_format = "INDIVIDUAL"
    f12(scene, scene.view_layers[0], write_still=True)
    depths = {view: layer_passes(tmp_path / f"stereo_{view}.exr", "ViewLayer")["Depth"][..., 0] for view in "LR"}
    for depth in depths.values():  # the cube's front face, 2.75 in front of both eyes
        front = np.abs(depth - 2.75) < 1e-3
        assert front.sum() > 20
    columns = {view: np.argwhere(np.abs(depth - 2.75) < 1e-3)[:, 1].mean() for view, depth in depths.items()}
    assert columns["L"] - columns["R"] > 1.0  # parallax: the near cube sits further right in the left eye


def test_a_border_render_writes_the_border_of_each_pass(addon, scene, tmp_path):
    ortho_camera(scene, 4.0)
    cube(scene, "Box", size=1.0).pass_index = 2
    full, _ = render_passes(scene, tmp_path, "full.exr", use_pass_z=True, use_pass_object_index=True)
    render = scene.render
    render.use_border, render.use_crop_to_border = True, True
    render.border_min_x, render.border_max_x, render.border_min_y, render.border_max_y = 0.25, 0.75, 0.5, 1.0
    border, _ = render_passes(scene, tmp_path, "border.exr")
    for name in ("Depth", "IndexOB"):  # rows 0..31 are the top half (border y 0.5..1), columns 16..47
        assert np.array_equal(border[name], full[name][:32, 16:48]), name


def test_more_outputs_than_a_draw_takes_go_into_a_second_draw(addon, scene, tmp_path):
    """Every surface pass and three light groups are 8 outputs: two draws of at most 6, the same passes."""
    from shaderdemo_addon.scene import render_passes as catalogue

    light_group_scene(scene, cel=True)
    flags = {flag: True for flag in catalogue.MADE} | {flag: True for flag in catalogue.OURS}
    passes, stats = render_passes(scene, tmp_path, use_pass_shadow_factors=True, **flags)
    assert {"render_pass_surfaces", "render_pass_surfaces_2"} <= set(stats["passes"])
    total = sum(passes[name] for name in GROUPS)
    assert np.abs(total - passes["Combined"][..., :3]).max() < 1e-3
    alone, _ = render_passes(scene, tmp_path, "normal.exr", **{flag: False for flag in flags})
    assert np.array_equal(alone["Combined_key"], passes["Combined_key"])


def test_the_first_samples_passes_are_drawn_once(addon, scene, tmp_path):
    """Depth and the indices keep the first sample: their draws run in it alone; Normal runs every sample."""
    ortho_camera(scene, 4.0)
    cube(scene, "Box", size=1.5).pass_index = 4
    scene.shaderdemo.sampling.render_samples = 8
    first, stats = render_passes(scene, tmp_path, use_pass_z=True, use_pass_object_index=True)
    assert stats["pass_runs"]["render_pass_depth"] == stats["pass_runs"]["render_pass_surfaces"] == 1
    assert stats["pass_runs"]["lit_objects"] == 8
    _, averaged = render_passes(scene, tmp_path, "normal.exr", use_pass_normal=True)
    assert averaged["pass_runs"]["render_pass_surfaces"] == 8
    assert np.all((first["IndexOB"] == 0) | (first["IndexOB"] == 4))
