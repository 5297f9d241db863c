"""Normal maps and bump (effects/normal_map) through F12: every tests/helpers/normal_map_cases.py scene
against EEVEE's pixels (tests/data/eevee_normal_maps.npz, made by benchmarks/eevee_normal_maps.py) within
a stated mean difference, and unlike the same scene without its normal input; the GPU's shading normal
(the Normal pass) against the float64 references on a plane whose tangent frame and texels are known;
the hard cases (strength 0 and huge, NaN and Inf texels, UVs that give no tangent) finite; an animation
render of two view layers into a multilayer EXR after an F12, in one process; and what is not drawn named:
another UV map, a tessellated mesh, a mesh without UVs."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
import pytest
from helpers import normal_map_cases as cases
from helpers.exr import layer_passes
from helpers.paths import DATA
from helpers.renders import f12, multilayer_exr, render_to_exr
from helpers.scenes import ortho_camera

from shaderdemo_addon.blender.demos import add_mesh
from shaderdemo_addon.effects.normal_map import bump_normal_reference, tangent_normal_reference
from shaderdemo_addon.render.renderer import last_frame_stats

EEVEE = np.load(DATA / "eevee_normal_maps.npz")
# Mean |ours - EEVEE| over the pixels both cover, measured 0.0013-0.0024 (0.0012 without a normal input: our
# and EEVEE's anti-aliasing and sphere differ by that); the normal maps change the image by 0.019-0.23.
MEAN_TOLERANCE = 0.004
SIZE = 64
# The plane tests' images are 8 bits a channel of k / 255, texels the references know exactly: float32 shading
# against float64, 1e-7 measured
REFERENCE_TOLERANCE = 1e-5
# Blender 4.2's Bump has no Filter Width: its slope is over a whole pixel, the 5.0.1 EEVEE images' over a tenth
# (0.0041 measured on 4.2.23)
BUMP_WIDTH_TOLERANCE = 0.006


def covered_difference(a: np.ndarray, b: np.ndarray) -> float:
    covered = (a[..., 3] > 0.999) & (b[..., 3] > 0.999)
    return float(np.abs(a[..., :3][covered] - b[..., :3][covered]).mean())


def case_scene(name: str):
    scene = bpy.data.scenes.new(f"normal map {name}")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "BLENDER"
    scene.shaderdemo.sampling.render_samples = 16
    cases.build(scene, name)
    return scene


@pytest.fixture(scope="module")
def plain(addon, tmp_path_factory):
    scene = case_scene("no normal input")
    return render_to_exr(scene, tmp_path_factory.mktemp("plain") / "plain.exr")


@pytest.mark.parametrize("name", [n for n in cases.CASES if n in EEVEE.files])
def test_each_case_matches_eevee_and_differs_from_no_normal_input(addon, plain, tmp_path, name):
    ours = render_to_exr(case_scene(name), tmp_path / "ours.exr")
    eevee = EEVEE[name].astype(np.float32)
    legacy_bump = "bump" in name and not bump_has_filter_width()
    assert covered_difference(ours, eevee) < (BUMP_WIDTH_TOLERANCE if legacy_bump else MEAN_TOLERANCE)
    if name != "no normal input":
        assert covered_difference(ours, plain) > 0.015  # the normal input is drawn
    assert not any("Normal" in w for w in last_frame_stats()["warnings"])


def bump_has_filter_width() -> bool:
    material = bpy.data.materials.new("Probe")
    if material.node_tree is None:
        material.use_nodes = True
    found = "Filter Width" in material.node_tree.nodes.new("ShaderNodeBump").inputs
    bpy.data.materials.remove(material)
    return found


def textured_plane(scene, material, size: float = 2.0, uvs: bool = True):
    """A plane filling the 2-unit orthographic view (UV (0, 0) bottom left), smooth, one quad."""
    def build(bm):
        if uvs:
            bm.loops.layers.uv.new("UVMap")
        bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=size / 2, calc_uvs=uvs)

    ob = add_mesh(scene, "Plane", build, (0.8, 0.8, 0.8, 1.0), True)
    ob.data.materials.clear()
    ob.data.materials.append(material)
    return ob


def image_material(kind: str, pixels: np.ndarray, **settings):
    """A Principled material whose Normal is a Normal Map (`kind` its space) or a BUMP of `pixels`
    (closest interpolation unless asked, so a pixel's texel is known)."""
    material = bpy.data.materials.new(f"Mapped {kind}")
    if material.node_tree is None:
        material.use_nodes = True
    nodes, links = material.node_tree.nodes, material.node_tree.links
    texture = nodes.new("ShaderNodeTexImage")
    texture.image = cases.new_image(f"pixels {kind}", pixels, float_buffer=False)
    texture.interpolation = settings.get("interpolation", "Closest")
    texture.extension = settings.get("extension", "REPEAT")
    principled = nodes["Principled BSDF"]
    if kind == "BUMP":
        node = nodes.new("ShaderNodeBump")
        node.inputs["Distance"].default_value = settings.get("distance", 0.1)
        node.inputs["Strength"].default_value = settings.get("strength", 1.0)
        links.new(texture.outputs["Color"], node.inputs["Height"])
    else:
        node = nodes.new("ShaderNodeNormalMap")
        node.space = kind
        node.uv_map = settings.get("uv_map", "")
        node.inputs["Strength"].default_value = settings.get("strength", 1.0)
        links.new(texture.outputs["Color"], node.inputs["Color"])
    links.new(node.outputs["Normal"], principled.inputs["Normal"])
    return material


def normal_pass(scene, tmp_path) -> np.ndarray:
    """F12 at 1 sample with the Normal pass: its pixels (row 0 at the top)."""
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.shaderdemo.sampling.render_samples = 1
    view_layer = scene.view_layers[0]
    view_layer.use_pass_normal = True
    multilayer_exr(scene, tmp_path / "normal.exr")
    f12(scene, view_layer, write_still=True)
    return layer_passes(tmp_path / "normal.exr", view_layer.name)["Normal"][..., :3]


def random_colors(seed: int = 3) -> np.ndarray:
    rng = np.random.default_rng(seed)
    rgb = np.concatenate([rng.uniform(0.1, 0.9, (SIZE, SIZE, 2)), rng.uniform(0.55, 1.0, (SIZE, SIZE, 1))], axis=-1)
    return np.concatenate([np.round(rgb * 255.0) / 255.0, np.ones((SIZE, SIZE, 1))], axis=-1)


@pytest.mark.parametrize("strength", [1.0, 0.4])
def test_tangent_space_normals_match_the_reference(scene, tmp_path, strength):
    pixels = random_colors()
    textured_plane(scene, image_material("TANGENT", pixels, strength=strength))
    ortho_camera(scene, scale=2.0)
    normals = normal_pass(scene, tmp_path)
    texels = pixels[::-1, :, :3]  # Blender's rows bottom-up, the pass's top-down
    n = np.broadcast_to([0.0, 0.0, 1.0], texels.shape)
    tangent = np.broadcast_to([1.0, 0.0, 0.0, 1.0], texels.shape[:2] + (4,))  # a grid's u runs along +x
    expected = tangent_normal_reference(n, tangent, texels, strength)
    assert np.abs(normals - expected).max() < REFERENCE_TOLERANCE
    assert np.abs(normals - n).mean() > 0.1  # the map tilts the normal


def test_object_space_normals_follow_the_objects_rotation(scene, tmp_path):
    pixels = random_colors(5)
    plane = textured_plane(scene, image_material("OBJECT", pixels))
    plane.rotation_euler = (0.0, 0.0, math.pi / 2)  # the map's object-space x is the world's y
    ortho_camera(scene, scale=2.0)
    normals = normal_pass(scene, tmp_path)
    texels = np.rot90(pixels[::-1, :, :3], k=1)  # the image turned with the plane
    object_normals = 2.0 * texels - 1.0
    world = np.stack([-object_normals[..., 1], object_normals[..., 0], object_normals[..., 2]], axis=-1)
    world /= np.linalg.norm(world, axis=-1, keepdims=True)
    front = world[..., 2] > 0.05  # normals the camera side keeps (a back-facing one is flipped: not compared)
    error = np.abs(normals - world).max(axis=-1)[front]
    assert error.max() < REFERENCE_TOLERANCE


def test_bump_of_a_height_ramp_matches_the_reference(scene, tmp_path):
    ramp = np.broadcast_to((40.0 + 2.0 * np.arange(SIZE))[None, :] / 255.0, (SIZE, SIZE))  # linear: bilinear is exact
    pixels = np.stack([ramp, ramp, ramp, np.ones_like(ramp)], axis=-1)
    material = image_material("BUMP", pixels, interpolation="Linear", extension="EXTEND", distance=0.1,
                              strength=0.8)
    textured_plane(scene, material)
    ortho_camera(scene, scale=2.0)
    normals = normal_pass(scene, tmp_path)
    pixel = 2.0 / SIZE
    width = material.node_tree.nodes["Bump"].inputs["Filter Width"].default_value \
        if "Filter Width" in material.node_tree.nodes["Bump"].inputs else 1.0
    height_step = 2.0 / 255.0 * width  # the height `width` of a pixel (a texel) to the right; none upwards
    expected = bump_normal_reference((0.0, 0.0, 1.0), (pixel, 0.0, 0.0), (0.0, pixel, 0.0), 0.5,
                                     0.5 + height_step, 0.5, 0.1, 0.8, width)
    inside = normals[4:-4, 4:-4]
    assert np.abs(inside - expected).max() < REFERENCE_TOLERANCE
    assert expected[0] < -0.01  # the slope tilts it against the rising height


@pytest.mark.parametrize("texel", [np.nan, np.inf, -np.inf, 1e30])
@pytest.mark.parametrize("kind, strength", [("TANGENT", 1e3), ("OBJECT", 1.0), ("BUMP", 1.0)])
def test_non_finite_texels_and_huge_strengths_stay_finite(scene, tmp_path, texel, kind, strength):
    pixels = random_colors(7)
    pixels[10:20, 10:20, :3] = texel
    textured_plane(scene, image_material(kind, pixels, strength=strength,
                                         **({"distance": 1e3} if kind == "BUMP" else {})))
    ortho_camera(scene, scale=2.0)
    normals = normal_pass(scene, tmp_path)
    assert np.isfinite(normals).all()
    assert np.allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=2e-3)


def test_strength_zero_keeps_the_mesh_normal_and_uvs_without_a_direction_stay_finite(scene, tmp_path):
    zero = textured_plane(scene, image_material("TANGENT", random_colors(), strength=0.0))
    ortho_camera(scene, scale=2.0)
    assert np.abs(normal_pass(scene, tmp_path) - [0.0, 0.0, 1.0]).max() < 1e-5
    uv = zero.data.uv_layers[0].uv
    uv.foreach_set("vector", np.zeros(len(uv) * 2, np.float32))  # every corner at one UV: MikkTSpace's fallback
    zero.data.materials[0].node_tree.nodes["Normal Map"].inputs["Strength"].default_value = 1.0
    zero.data.update()
    normals = normal_pass(scene, tmp_path)
    assert np.isfinite(normals).all() and np.allclose(np.linalg.norm(normals, axis=-1), 1.0, atol=1e-4)


def test_what_is_not_drawn_is_named(scene, tmp_path):
    without_uvs = textured_plane(scene, image_material("TANGENT", random_colors()), uvs=False)
    other = textured_plane(scene, image_material("TANGENT", random_colors(), uv_map="Second"))
    other.data.uv_layers.new(name="Second")
    other.location.x = 3.0
    ortho_camera(scene, scale=8.0)
    render_to_exr(scene, tmp_path / "named.exr", as_active=True)
    warnings = last_frame_stats()["warnings"]
    assert any(f"object '{without_uvs.name}': its mesh has no UV map" in w for w in warnings)
    assert any(f"object '{other.name}'" in w and "through the UV map 'Second'" in w for w in warnings)


def test_a_scene_without_normal_inputs_compiles_none_of_it(scene, tmp_path):
    plane = textured_plane(scene, bpy.data.materials.new("Plain"))
    ortho_camera(scene, scale=2.0)
    render_to_exr(scene, tmp_path / "plain.exr", as_active=True)
    assert "normal_map" not in str(last_frame_stats()["slot_fillers"])
    plane.data.materials[0] = image_material("TANGENT", random_colors())
    render_to_exr(scene, tmp_path / "mapped.exr", as_active=True)
    assert "normal_map" in str(last_frame_stats()["slot_fillers"])


def test_a_tessellated_mesh_keeps_its_normals_under_a_tangent_space_map_and_says_so(scene, tmp_path):
    plane = textured_plane(scene, image_material("TANGENT", random_colors()))
    ortho_camera(scene, scale=2.0)
    plane.shaderdemo.tessellation.enabled = True
    plane.shaderdemo.tessellation.edge_factor = plane.shaderdemo.tessellation.inside_factor = 2.0
    normals = normal_pass(scene, tmp_path)
    assert np.abs(normals - [0.0, 0.0, 1.0]).max() < 1e-5  # the subdivided corners have no tangents
    assert any(f"object '{plane.name}'" in w and "tessellated mesh" in w for w in last_frame_stats()["warnings"])


def test_animation_render_of_two_view_layers_draws_the_map_in_each_as_f12_does(scene, tmp_path):
    """One path after another in one process: F12's Normal pass, then bpy.ops.render.render(animation=True)
    of two frames into a multilayer EXR with two view layers, each with the Normal pass: every layer of
    every frame holds the same mapped normals as the F12."""
    from helpers.exr import read_passes

    pixels = random_colors(11)
    textured_plane(scene, image_material("TANGENT", pixels))
    ortho_camera(scene, scale=2.0)
    still = normal_pass(scene, tmp_path)
    second = scene.view_layers.new("Second")
    second.use_pass_normal = True
    multilayer_exr(scene, tmp_path / "frame_")
    scene.frame_start, scene.frame_end = 1, 2
    f12(scene, scene.view_layers[0], animation=True)
    for frame in (1, 2):
        channels = read_passes(tmp_path / f"frame_{frame:04d}.exr")
        for layer in (scene.view_layers[0].name, "Second"):
            assert np.abs(channels[layer, "Normal"][..., :3] - still).max() < REFERENCE_TOLERANCE
    assert np.abs(still - [0.0, 0.0, 1.0]).mean() > 0.1  # the map is drawn
