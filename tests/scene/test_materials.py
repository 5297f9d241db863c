"""Node materials read as EEVEE renders them (issue 25, findings 2, 3 and 8): each node kind through
F12 (`bpy.ops.render.render(write_still=True)`) against EEVEE's pixels, the image as the base colour
(not darkened by the Viewport Display colour), emission after lighting, Blended materials sorted and
premultiplied over a transparent film, Dithered and Alpha Clip, and a warning naming the material
and the node this reader does not know."""

from __future__ import annotations

import bpy
import numpy as np
import pytest

from helpers import material_cases as cases
from helpers.renders import render_to_exr

# EEVEE's pixels for tests/helpers/material_cases.py (benchmarks/eevee_materials.py on Blender 5.0.1, llvmpipe,
# 32x32, 16 samples, filter 0; EEVEE is not run here): RGBA means for 'mean' cases, the 4x4 grid of
# block centres (rgb, rows bottom-up) for 'grid' ones. EEVEE keeps half floats: 0.8 -> 0.80029.
EEVEE = {
    'principled base color': [0.80029, 0.09967, 0.09967, 1.0],
    'principled emission': [2.0, 1.0, 0.0, 1.0],
    'diffuse bsdf': [0.19934, 0.50049, 0.69971, 1.0],
    'emission shader': [0.0, 1.0, 0.5, 1.0],
    'background shader': [0.59961, 0.3999, 0.19995, 1.0],
    'mix shader principled + emission': [0.6001, 0.07428, 0.32422, 1.0],
    'add shader principled + emission': [1.19922, 0.89941, 0.6001, 1.0],
    'image texture': [[[0.0, 0.0, 0.25024], [0.33325, 0.0, 0.74951], [0.6665, 0.0, 0.25024], [1.0, 0.0, 0.74951]], [[0.0, 0.33325, 0.74951], [0.33325, 0.33325, 0.25024], [0.6665, 0.33325, 0.74951], [1.0, 0.33325, 0.25024]], [[0.0, 0.6665, 0.25024], [0.33325, 0.6665, 0.74951], [0.6665, 0.6665, 0.25024], [1.0, 0.6665, 0.74951]], [[0.0, 1.0, 0.74951], [0.33325, 1.0, 0.25024], [0.6665, 1.0, 0.74951], [1.0, 1.0, 0.25024]]],
    'image repeat': [[[0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988], [0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988]], [[0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988], [0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988]], [[0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988], [0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988]], [[0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988], [0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988]]],
    'image extend': [[[0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988], [1.0, 0.16663, 0.49988], [1.0, 0.16663, 0.49988]], [[0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988], [1.0, 0.83325, 0.49988], [1.0, 0.83325, 0.49988]], [[0.16663, 1.0, 0.49988], [0.83325, 1.0, 0.49988], [1.0, 1.0, 0.25024], [1.0, 1.0, 0.25024]], [[0.16663, 1.0, 0.49988], [0.83325, 1.0, 0.49988], [1.0, 1.0, 0.25024], [1.0, 1.0, 0.25024]]],
    'image clip': [[[0.16663, 0.16663, 0.49988], [0.83325, 0.16663, 0.49988], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0.16663, 0.83325, 0.49988], [0.83325, 0.83325, 0.49988], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]], [[0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]],
    'image x mix multiply': [[[0.0, 0.0, 0.19934], [0.16614, 0.0, 0.6001], [0.33325, 0.0, 0.19934], [0.50049, 0.0, 0.6001]], [[0.0, 0.33325, 0.6001], [0.16614, 0.33325, 0.19934], [0.33325, 0.33325, 0.6001], [0.50049, 0.33325, 0.19934]], [[0.0, 0.6665, 0.19934], [0.16614, 0.6665, 0.6001], [0.33325, 0.6665, 0.19934], [0.50049, 0.6665, 0.6001]], [[0.0, 1.0, 0.6001], [0.16614, 1.0, 0.19934], [0.33325, 1.0, 0.6001], [0.50049, 1.0, 0.19934]]],
    'color attribute (point, default)': [[[0.12216, 0.58862, 0.28882], [0.3125, 0.4812, 0.26855], [0.51239, 0.37378, 0.24115], [0.7124, 0.26611, 0.21326]], [[0.26242, 0.60645, 0.26855], [0.14734, 0.5058, 0.46143], [0.3374, 0.39844, 0.44092], [0.53735, 0.29077, 0.41357]], [[0.41235, 0.62378, 0.24115], [0.28735, 0.52368, 0.44092], [0.17249, 0.42334, 0.63428], [0.3623, 0.31616, 0.61377]], [[0.5625, 0.64136, 0.21326], [0.43726, 0.54102, 0.41357], [0.31226, 0.44116, 0.61377], [0.19739, 0.34058, 0.80664]]],
    'color attribute (corner, named)': [[[0.86157, 0.26416, 0.10651], [0.69824, 0.28833, 0.29883], [0.52441, 0.31348, 0.49811], [0.35083, 0.33813, 0.69702]], [[0.67285, 0.37109, 0.12682], [0.81274, 0.38892, 0.10651], [0.64941, 0.41333, 0.29883], [0.47583, 0.43799, 0.49811]], [[0.47339, 0.47852, 0.15369], [0.62402, 0.49622, 0.12682], [0.76392, 0.51416, 0.10651], [0.60059, 0.53857, 0.29883]], [[0.27441, 0.58569, 0.18103], [0.42456, 0.60327, 0.15369], [0.5752, 0.62085, 0.12682], [0.71533, 0.63867, 0.10651]]],
    'attribute node': [[[0.12216, 0.58862, 0.28882], [0.3125, 0.4812, 0.26855], [0.51239, 0.37378, 0.24115], [0.7124, 0.26611, 0.21326]], [[0.26242, 0.60645, 0.26855], [0.14734, 0.5058, 0.46143], [0.3374, 0.39844, 0.44092], [0.53735, 0.29077, 0.41357]], [[0.41235, 0.62378, 0.24115], [0.28735, 0.52368, 0.44092], [0.17249, 0.42334, 0.63428], [0.3623, 0.31616, 0.61377]], [[0.5625, 0.64136, 0.21326], [0.43726, 0.54102, 0.41357], [0.31226, 0.44116, 0.61377], [0.19739, 0.34058, 0.80664]]],
    'mix color': [0.74951, 0.0, 0.25024, 1.0],
    'mix color multiply': [0.6001, 0.44946, 0.30005, 1.0],
    'invert': [0.80029, 0.39966, 0.09967, 1.0],
    'hue saturation': [0.96045, 0.85205, 0.53955, 1.0],
    'blended 0.3': [[0.2998, 0.0, 0.0, 0.30029], [0.2998, 0.69971, 0.0, 1.0]],
}
# Our lighting is Lambert and EEVEE's Principled with roughness 1 and no specular is too; what is left
# is EEVEE's half-float rounding (measured: at most 8e-4).
TOLERANCE = 2e-3


def f12(scene, tmp_path, name="f12") -> np.ndarray:
    return render_to_exr(scene, tmp_path / f"{name}.exr", as_active=True).astype(np.float64)


@pytest.fixture
def material_scene(scene):
    """conftest's empty scene (material_cases.base_scene sets the Blender units, the World, the size);
    the materials made go with it."""
    before = set(bpy.data.materials)
    yield scene
    for ob in scene.objects:
        if ob.type == "MESH":
            ob.data.materials.clear()
    bpy.data.batch_remove([m for m in bpy.data.materials if m not in before])


@pytest.mark.parametrize("name", list(cases.CASES))
def test_each_node_kind_renders_as_eevee(addon, material_scene, tmp_path, name):
    cases.build_case(material_scene, name)
    image = f12(material_scene, tmp_path)
    kind = cases.CASES[name][2]
    got = image.reshape(-1, 4).mean(axis=0) if kind == "mean" else cases.grid_means(image)[..., :3]
    np.testing.assert_allclose(got, np.array(EEVEE[name]), atol=TOLERANCE, rtol=TOLERANCE)
    assert not [w for w in addon.last_frame_stats()["warnings"] if "material" in w]


def test_the_image_is_the_base_colour_not_darkened(addon, material_scene, tmp_path):
    """Finding 3: a texel of 0.5 rendered 0.40 (x the default Viewport Display grey 0.8)."""
    _, material = cases.build_case(material_scene, "image texture")
    assert tuple(material.diffuse_color)[:3] == pytest.approx((0.8, 0.8, 0.8))
    got = cases.grid_means(f12(material_scene, tmp_path))
    np.testing.assert_allclose(got[..., :3], cases.TEXELS[..., :3], atol=3e-4)  # a half-float texture


def _blended(scene, name, color, alpha, z, method="BLENDED"):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-1, -1, z), (1, -1, z), (1, 1, z), (-1, 1, z)], [], [(0, 1, 2, 3)])
    material, _, _, principled, _ = cases.node_material(name)
    principled.inputs["Base Color"].default_value = (*color, 1.0)
    principled.inputs["Alpha"].default_value = alpha
    material.surface_render_method = method
    mesh.materials.append(material)
    ob = bpy.data.objects.new(name, mesh)
    scene.collection.objects.link(ob)
    return ob


def test_blended_alpha_over_film_and_opaque(addon, material_scene, tmp_path):
    """Finding 8: Alpha 0.3, Blended, was drawn opaque. Premultiplied over the transparent film
    (left) and over an opaque green plane (right), as EEVEE gives it."""
    cases.blended_scene(material_scene)
    image = f12(material_scene, tmp_path)
    half = cases.SIZE // 2
    left, right = image[:, :half - 2].reshape(-1, 4).mean(0), image[:, half + 2:].reshape(-1, 4).mean(0)
    np.testing.assert_allclose(left, EEVEE["blended 0.3"][0], atol=TOLERANCE)
    np.testing.assert_allclose(right, EEVEE["blended 0.3"][1], atol=TOLERANCE)
    np.testing.assert_allclose(left, (0.3, 0.0, 0.0, 0.3), atol=1e-6)  # exact premultiplied
    assert "blended_objects" in addon.last_frame_stats()["passes"]


@pytest.mark.parametrize("nearest_first", [False, True])
def test_blended_objects_are_sorted_back_to_front(addon, material_scene, tmp_path, nearest_first):
    """Red (0.5) 0.5 m above blue (0.5) over the film, whichever was added first: red over blue."""
    cases.base_scene(material_scene).hide_render = True
    material_scene.render.film_transparent = True
    planes = [("Red", (1.0, 0.0, 0.0), 0.6), ("Blue", (0.0, 0.0, 1.0), 0.1)]
    for name, color, z in (planes if nearest_first else planes[::-1]):
        _blended(material_scene, name, color, 0.5, z)
    pixel = f12(material_scene, tmp_path).reshape(-1, 4).mean(0)
    blue = np.array([0.0, 0.0, 0.5, 0.5])
    expected = np.array([0.5, 0.0, 0.0, 0.5]) + 0.5 * blue  # red over blue, premultiplied
    np.testing.assert_allclose(pixel, expected, atol=1e-5)


def test_dithered_alpha_covers_its_fraction(addon, material_scene, tmp_path):
    """Dithered (Blender 4.2+'s default method): each pixel is drawn or not, on about alpha of them."""
    cases.base_scene(material_scene).hide_render = True
    material_scene.render.film_transparent = True
    _blended(material_scene, "Dither", (1.0, 0.0, 0.0), 0.3, 0.0, method="DITHERED")
    image = f12(material_scene, tmp_path)
    alpha = image[..., 3]
    assert set(np.unique(alpha)) <= {0.0, 1.0}
    assert abs(alpha.mean() - 0.3) < 0.05


@pytest.mark.parametrize("alpha, drawn", [(0.4, False), (0.6, True)])
def test_alpha_clip(addon, material_scene, tmp_path, alpha, drawn):
    """Alpha Clip as Blender 4.2+ writes it (and its versioning of older files): a Math Greater Than
    of the alpha and the threshold into the Principled Alpha; here of an image's alpha."""
    cases.base_scene(material_scene).hide_render = True
    material_scene.render.film_transparent = True
    ob = _blended(material_scene, "Clip", (1.0, 0.0, 0.0), 1.0, 0.0, method="DITHERED")
    tree = ob.data.materials[0].node_tree
    image = bpy.data.images.new("ClipAlpha", 2, 2, alpha=True, float_buffer=True)
    image.pixels.foreach_set(np.tile([1.0, 1.0, 1.0, alpha], 4).astype(np.float32))
    texture, greater = tree.nodes.new("ShaderNodeTexImage"), tree.nodes.new("ShaderNodeMath")
    texture.image, greater.operation = image, "GREATER_THAN"
    greater.inputs[1].default_value = 0.5
    tree.links.new(texture.outputs["Alpha"], greater.inputs[0])
    tree.links.new(greater.outputs[0], tree.nodes["Principled BSDF"].inputs["Alpha"])
    rendered = f12(material_scene, tmp_path)
    bpy.data.images.remove(image)
    np.testing.assert_allclose(rendered[..., 3], 1.0 if drawn else 0.0)
    if drawn:
        np.testing.assert_allclose(rendered[..., :3].reshape(-1, 3).mean(0), (1.0, 0.0, 0.0), atol=1e-5)


def test_an_unknown_node_falls_back_with_a_warning(addon, material_scene, tmp_path):
    plane = cases.base_scene(material_scene)
    material, nodes, links, principled, _ = cases.node_material("Noisy")
    material.diffuse_color = (0.2, 0.4, 0.6, 1.0)
    noise = nodes.new("ShaderNodeTexNoise")
    links.new(noise.outputs["Color"], principled.inputs["Base Color"])
    plane.data.materials.append(material)
    pixel = f12(material_scene, tmp_path).reshape(-1, 4).mean(0)
    np.testing.assert_allclose(pixel[:3], (0.2, 0.4, 0.6), atol=1e-5)  # lit by the sun: the albedo
    warnings = [w for w in addon.last_frame_stats()["warnings"] if "Noisy" in w]
    assert len(warnings) == 1 and "Noise Texture" in warnings[0] or "ShaderNodeTexNoise" in warnings[0]


def test_a_material_without_nodes_keeps_its_viewport_colour(addon, material_scene, tmp_path):
    plane = cases.base_scene(material_scene)
    material = bpy.data.materials.new("Plain")
    material.diffuse_color = (0.1, 0.7, 0.3, 1.0)
    if bpy.app.version >= (5, 0, 0):
        pytest.skip("Blender 5.0: every material has nodes (use_nodes = False does nothing)")
    material.use_nodes = False
    plane.data.materials.append(material)
    pixel = f12(material_scene, tmp_path).reshape(-1, 4).mean(0)
    np.testing.assert_allclose(pixel[:3], (0.1, 0.7, 0.3), atol=1e-5)


def test_image_alpha_blends(addon, material_scene, tmp_path):
    """An Image Texture's Alpha into the Principled Alpha, Blended: premultiplied by each texel's alpha."""
    plane = cases.base_scene(material_scene)
    material_scene.render.film_transparent = True
    material, nodes, links, principled, _ = cases.node_material("ImageAlpha")
    material.surface_render_method = "BLENDED"
    image = bpy.data.images.new("HalfAlpha", 2, 2, alpha=True, float_buffer=True)
    image.colorspace_settings.name = "Non-Color"
    image.pixels.foreach_set(np.tile([0.5, 0.25, 1.0, 0.4], 4).astype(np.float32))
    node = nodes.new("ShaderNodeTexImage")
    node.image = image
    links.new(node.outputs["Color"], principled.inputs["Base Color"])
    links.new(node.outputs["Alpha"], principled.inputs["Alpha"])
    plane.data.materials.append(material)
    pixel = f12(material_scene, tmp_path).reshape(-1, 4).mean(0)
    bpy.data.images.remove(image)
    np.testing.assert_allclose(pixel, (0.5 * 0.4, 0.25 * 0.4, 0.4, 0.4), atol=1e-4)


def test_a_missing_colour_attribute_is_named(addon, material_scene, tmp_path):
    plane, _ = cases.build_case(material_scene, "color attribute (point, default)")
    plane.data.color_attributes.remove(plane.data.color_attributes["Col"])
    pixel = f12(material_scene, tmp_path).reshape(-1, 4).mean(0)
    np.testing.assert_allclose(pixel[:3], 1.0, atol=1e-5)  # the factor alone
    assert any("MaterialPlane" in w and "colour attribute" in w for w in addon.last_frame_stats()["warnings"])


def test_the_panel_shows_what_the_material_gives(addon, material_scene):
    from helpers.panels import LabelRecorder

    from shaderdemo_addon.blender import ui

    plane, material = cases.build_case(material_scene, "principled emission")
    layout = LabelRecorder()
    ui.draw_material(layout, material)
    assert layout.labels[0] == f"{material.name}: Principled BSDF 'Principled BSDF'"
    assert "Emission 2, 1, 0" in layout.labels
    textured, nodes, links, principled, _ = cases.node_material("Textured")
    image = nodes.new("ShaderNodeTexImage")
    image.image = cases.test_image()
    links.new(image.outputs["Color"], principled.inputs["Base Color"])
    layout = LabelRecorder()
    ui.draw_material(layout, textured)
    assert layout.labels[0] == f"{textured.name}: Principled BSDF 'Principled BSDF' + image 'MaterialTexels'"
    principled.inputs["Metallic"].default_value = 1.0
    layout = LabelRecorder()
    ui.draw_material(layout, textured)
    assert layout.labels[1].startswith("Principled: metallic 1, roughness 1, IOR 1.5")


@pytest.mark.parametrize("what", ["base", "emission", "alpha", "hue"])
def test_bad_node_values_are_clamped_with_a_warning(addon, material_scene, tmp_path, what):
    """NaN and huge numbers in node inputs (Blender's setters let NaN through) never reach a shader."""
    nan = float("nan")
    plane = cases.base_scene(material_scene)
    material, nodes, links, principled, _ = cases.node_material("Bad")
    if what == "base":
        principled.inputs["Base Color"].default_value = (nan, 0.5, 1e30, 1.0)
    elif what == "emission":
        principled.inputs["Emission Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        principled.inputs["Emission Strength"].default_value = nan
    elif what == "alpha":
        principled.inputs["Alpha"].default_value = nan
        material.surface_render_method = "BLENDED"
    else:
        hue = nodes.new("ShaderNodeHueSaturation")
        hue.inputs["Hue"].default_value = nan
        links.new(hue.outputs["Color"], principled.inputs["Base Color"])
    plane.data.materials.append(material)
    image = f12(material_scene, tmp_path)
    assert np.isfinite(image).all()
    warnings = [w for w in addon.last_frame_stats()["warnings"] if f"material '{material.name}'" in w]
    assert warnings
    if what == "alpha":  # taken as 1 (opaque)
        np.testing.assert_allclose(image[..., 3], 1.0)


def test_the_active_render_uv_map_is_drawn(addon, material_scene, tmp_path):
    """An Image Texture with nothing in its Vector reads the active *render* UV map, as EEVEE does,
    whichever map is active for editing."""
    plane, _ = cases.build_case(material_scene, "image texture")
    edited = plane.data.uv_layers.new(name="Edited")
    edited.uv.foreach_set("vector", np.zeros(len(plane.data.loops) * 2, np.float32))
    plane.data.uv_layers.active = edited
    plane.data.uv_layers["UVMap"].active_render = True
    got = cases.grid_means(f12(material_scene, tmp_path))
    np.testing.assert_allclose(got[..., :3], cases.TEXELS[..., :3], atol=3e-4)
