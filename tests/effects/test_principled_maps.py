"""Principled inputs from images (scene/principled_maps.py, effects/principled_maps): Metallic, Roughness
and Specular IOR Level through the node chains users and the glTF importer build, against a float64
reference of each texel written out by hand here (Blender's node math and the socket's clamp), the hard
values (a chain leaving [0, 1], division by 0, powers of negatives, log 0: none may reach the shader), a
missing or unloadable image (EEVEE's magenta, named), a material of several slots, what a constant-input
material compiles (nothing more), and F12 against EEVEE's images (benchmarks/eevee_principled_textures.py
-> tests/data/eevee_principled_textures.npz / .json)."""

from __future__ import annotations

import json
from dataclasses import replace

import bpy
import numpy as np
import pytest

from helpers import material_cases
from helpers import principled_cases as spheres
from helpers import principled_map_cases as cases
from helpers.paths import TESTS
from helpers.renders import render_to_exr

from shaderdemo_addon.effects.lit.principled_reference import principled_reference
from shaderdemo_addon.scene import principled_maps
from shaderdemo_addon.scene.materials import material_look

GPU_TOLERANCE = 2e-3  # per pixel, GPU against the float64 reference (the split-sum table's interpolation)


def _math(nodes, links, operation, first, second=None, value=0.0, clamp=False):
    """A Math node of `first` (a socket, or a number) and `second` (a socket, or the number `value`)."""
    node = nodes.new("ShaderNodeMath")
    node.operation, node.use_clamp = operation, clamp
    for index, given in enumerate((first, second if second is not None else value)):
        if isinstance(given, (int, float)):
            node.inputs[index].default_value = given
        else:
            links.new(given, node.inputs[index])
    return node.outputs[0]


def _separate(nodes, links, color):
    node = nodes.new("ShaderNodeSeparateColor")
    links.new(color, node.inputs["Color"])
    return node.outputs


def gltf(nodes, links, principled, tex):
    rgb = _separate(nodes, links, tex.outputs["Color"])
    links.new(_math(nodes, links, "MULTIPLY", rgb["Green"], value=0.9), principled.inputs["Roughness"])
    links.new(rgb["Blue"], principled.inputs["Metallic"])


def out_of_range(nodes, links, principled, tex):
    rgb = _separate(nodes, links, tex.outputs["Color"])
    scaled = _math(nodes, links, "SUBTRACT", _math(nodes, links, "MULTIPLY", rgb["Red"], value=5.0), value=2.0)
    links.new(scaled, principled.inputs["Roughness"])
    remap = nodes.new("ShaderNodeMapRange")
    remap.clamp = False
    for name, value in (("From Min", 0.25), ("From Max", 0.75), ("To Min", -1.0), ("To Max", 2.0)):
        remap.inputs[name].default_value = value
    links.new(rgb["Green"], remap.inputs["Value"])
    links.new(remap.outputs["Result"], principled.inputs["Metallic"])


def nan_math(nodes, links, principled, tex):
    rgb = _separate(nodes, links, tex.outputs["Color"])
    links.new(_math(nodes, links, "DIVIDE", 0.1, rgb["Red"]), principled.inputs["Roughness"])
    below = _math(nodes, links, "SUBTRACT", rgb["Green"], value=0.5)
    links.new(_math(nodes, links, "POWER", below, value=0.5), principled.inputs["Metallic"])
    logarithm = _math(nodes, links, "LOGARITHM", rgb["Blue"], value=0.5)
    links.new(_math(nodes, links, "SQRT", logarithm), principled.inputs["Specular IOR Level"])


def ramp_and_alpha(nodes, links, principled, tex):
    rgb = _separate(nodes, links, tex.outputs["Color"])
    ramp = nodes.new("ShaderNodeValToRGB")
    ramp.color_ramp.interpolation = "CONSTANT"
    elements = ramp.color_ramp.elements
    elements[0].position, elements[0].color = 0.0, (0.1, 0.1, 0.1, 1.0)
    elements[1].position, elements[1].color = 0.8, (1.0, 1.0, 1.0, 1.0)
    for position, value in ((0.3, 0.6), (0.6, 0.25)):
        elements.new(position).color = (value, value, value, 1.0)
    links.new(rgb["Red"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], principled.inputs["Roughness"])
    links.new(tex.outputs["Alpha"], principled.inputs["Metallic"])


def mix_invert_clamp(nodes, links, principled, tex):
    invert = nodes.new("ShaderNodeInvert")
    invert.inputs["Fac"].default_value = 0.75
    links.new(tex.outputs["Color"], invert.inputs["Color"])
    rgb = _separate(nodes, links, invert.outputs["Color"])
    mix = nodes.new("ShaderNodeMix")
    mix.data_type = "FLOAT"
    mix.inputs[0].default_value, mix.inputs[3].default_value = 0.3, 0.9
    links.new(rgb["Red"], mix.inputs[2])
    links.new(mix.outputs[0], principled.inputs["Metallic"])
    clamp = nodes.new("ShaderNodeClamp")
    clamp.inputs["Min"].default_value, clamp.inputs["Max"].default_value = 0.2, 0.6
    links.new(_separate(nodes, links, tex.outputs["Color"])["Green"], clamp.inputs["Value"])
    links.new(clamp.outputs[0], principled.inputs["Roughness"])


def _ramp_constant(x):
    return np.select([x >= 0.8, x >= 0.6, x >= 0.3], [1.0, 0.25, 0.6], 0.1)


def _safe(values):
    return np.nan_to_num(values, nan=0.0, posinf=0.0, neginf=0.0)


GRID_CASES = {  # name -> (builder, texel rgba (..., 4) -> {input: the value Blender's nodes give})
    "gltf": (gltf, lambda t: {"Roughness": 0.9 * t[..., 1], "Metallic": t[..., 2]}),
    "out of range": (out_of_range, lambda t: {"Roughness": 5.0 * t[..., 0] - 2.0,
                                              "Metallic": (t[..., 1] - 0.25) / 0.5 * 3.0 - 1.0}),
    "nan math": (nan_math, lambda t: {
        "Roughness": np.where(t[..., 0] != 0.0, 0.1 / np.where(t[..., 0] != 0.0, t[..., 0], 1.0), 0.0),
        "Metallic": np.where(t[..., 1] >= 0.5, np.sqrt(np.maximum(t[..., 1] - 0.5, 0.0)), 0.0),
        "Specular IOR Level": np.sqrt(np.maximum(_safe(np.where(t[..., 2] > 0.0, np.log(np.maximum(t[..., 2], 1e-300))
                                                                / np.log(0.5), 0.0)), 0.0))}),
    "ramp and alpha": (ramp_and_alpha, lambda t: {"Roughness": _ramp_constant(t[..., 0]), "Metallic": t[..., 3]}),
    "mix invert clamp": (mix_invert_clamp, lambda t: {
        "Metallic": 0.7 * (0.25 * t[..., 0] + 0.75 * (1.0 - t[..., 0])) + 0.3 * 0.9,
        "Roughness": np.clip(t[..., 1], 0.2, 0.6)}),
}


def socket_clamped(values: dict) -> dict:
    """As the Principled takes them (EEVEE): metallic and roughness in [0, 1], Specular IOR Level >= 0."""
    return {name: np.clip(v, 0.0, 1.0) if name != "Specular IOR Level" else np.maximum(v, 0.0)
            for name, v in values.items()}


@pytest.fixture
def grid(scene):
    pixels = cases.grid_pixels()
    ob, principled, tex, nodes, links = cases.build_grid(scene, pixels)
    principled.inputs["Base Color"].default_value = spheres.GREY
    return scene, ob, principled, tex, nodes, links, pixels


def grid_reference(scene, ob, pixels, expected) -> tuple[np.ndarray, np.ndarray]:
    """(the pixels inside the texels' blocks (rows, cols), their float64 colour): each texel's inputs by
    `expected`, socket-clamped, through principled_reference on the flat square (normal and view +Z)."""
    snapshot = spheres.snapshot_of(scene)
    look = next(o for o in snapshot.objects if o.name == ob.name).material(0)
    rows, cols, texels = cases.block_centres()
    values = socket_clamped(expected(pixels))
    out = np.zeros((len(rows), 3))
    up = np.array([[0.0, 0.0, 1.0]])
    for j in range(cases.GRID):
        for i in range(cases.GRID):
            inputs = {name: float(v[j, i]) for name, v in values.items()}
            bsdf = replace(look.bsdf, maps=None, metallic=inputs.get("Metallic", look.bsdf.metallic),
                           roughness=inputs.get("Roughness", look.bsdf.roughness),
                           specular_level=inputs.get("Specular IOR Level", look.bsdf.specular_level))
            color = principled_reference(up, up, up, look.base_color[:3], bsdf, snapshot.suns, (),
                                         snapshot.values.ambient)
            out[(texels[:, 0] == j) & (texels[:, 1] == i)] = color[0]
    return (rows, cols), out


@pytest.mark.parametrize("name", list(GRID_CASES))
def test_gpu_matches_the_float64_reference_per_texel(addon, grid, name):
    """Each texel's block of the flat square against principled_reference of the inputs Blender's nodes give
    that texel (written out here, socket-clamped): within GPU_TOLERANCE, finite everywhere; the chain's
    table (scene/principled_maps.py) against the same values at the texels to 1e-6."""
    scene, ob, principled, tex, nodes, links, pixels = grid
    build, expected = GRID_CASES[name]
    build(nodes, links, principled, tex)
    look = material_look(ob.active_material)
    assert look.bsdf.maps is not None and not look.unread, look.unread
    table = look.bsdf.maps.table(look.bsdf.ior)
    for input_name, values in socket_clamped(expected(pixels)).items():
        row = principled_maps.MAPPED.index(input_name)
        x = pixels @ table[row, 0].astype(np.float64)
        got = np.interp(x, np.linspace(0.0, 1.0, principled_maps.TABLE_SIZE), table[row, 1:, 0])
        want = principled_maps.socket_value(input_name, values, look.bsdf.ior)
        assert np.allclose(got, want, atol=1e-6), input_name
    image = addon.render_image(scene)
    assert np.isfinite(image).all()
    (rows, cols), reference = grid_reference(scene, ob, pixels, expected)
    error = np.abs(image[rows, cols, :3] - reference)
    assert error.max() < GPU_TOLERANCE, error.max()
    assert np.ptp(reference, axis=0).max() > 0.05  # the texels differ (the image is read, not a constant)


def test_a_missing_or_unloadable_image_is_magenta_and_named(addon, grid):
    """An Image Texture without an image reads EEVEE's magenta (1, 0, 1): G = 0 -> roughness 0, B = 1 ->
    metallic 1, named in the material's warning; an image whose file is gone is drawn magenta by the
    renderer's missing-image texel, named too; both finite."""
    from shaderdemo_addon.render.renderer import last_frame_stats

    scene, ob, principled, tex, nodes, links, pixels = grid
    gltf(nodes, links, principled, tex)
    image = tex.image
    tex.image = None
    look = material_look(ob.active_material)
    assert look.bsdf.maps is None and look.bsdf.roughness == 0.0 and look.bsdf.metallic == 1.0
    rendered = addon.render_image(scene)
    assert np.isfinite(rendered).all()
    assert any(f"node '{tex.name}', which has no image" in w for w in last_frame_stats()["warnings"])
    gone = bpy.data.images.new("Gone", 4, 4)
    gone.source, gone.filepath = "FILE", "//no such folder/gone.png"
    tex.image = gone
    drawn = addon.render_image(scene)
    assert np.isfinite(drawn).all()
    assert any("'Gone' could not be loaded" in w for w in last_frame_stats()["warnings"])
    assert np.allclose(drawn, rendered, atol=1e-4)  # the same magenta texel read through the image path
    bpy.data.images.remove(gone)
    tex.image = image


def test_what_is_not_read_is_named_and_drawn_at_the_socket_value(addon, grid):
    """An object attribute into Roughness, a second image, an HSV Separate Color, a Mapping into the image's
    Vector: each named (material, node, socket), the rest of the material drawn."""
    scene, ob, principled, tex, nodes, links, pixels = grid
    attribute = nodes.new("ShaderNodeAttribute")
    attribute.attribute_type, attribute.attribute_name = "OBJECT", "rough"
    links.new(attribute.outputs["Fac"], principled.inputs["Roughness"])
    other = cases.image_node(nodes, cases.new_image("Other map", cases.gray_pixels()))
    links.new(other.outputs["Color"], principled.inputs["Specular IOR Level"])
    hsv = nodes.new("ShaderNodeSeparateColor")
    hsv.mode = "HSV"
    links.new(tex.outputs["Color"], hsv.inputs["Color"])
    links.new(hsv.outputs[2], principled.inputs["Metallic"])
    look = material_look(ob.active_material)
    unread = " ".join(look.unread)
    assert f"'Roughness' comes from node '{attribute.name}'" in unread and "separates HSV" in unread
    assert look.bsdf.maps is not None and [n for n, _ in look.bsdf.maps.inputs] == ["Specular IOR Level"]
    links.new(tex.outputs["Color"], principled.inputs["Roughness"])  # a second image beside 'Other map'
    unread = " ".join(material_look(ob.active_material).unread)
    assert "a second image" in unread
    mapping = nodes.new("ShaderNodeMapping")
    links.new(mapping.outputs[0], tex.inputs["Vector"])  # the image the maps read (Roughness's, read first)
    look = material_look(ob.active_material)
    assert look.bsdf.maps is None and f"node '{mapping.name}'" in " ".join(look.unread)
    assert np.isfinite(addon.render_image(scene)).all()


def test_a_colour_attribute_feeds_the_inputs_as_an_image_does(addon, grid):
    """A Color Attribute (corner colours constant per block of the square) through Separate Color into
    Roughness and Metallic: each block against the reference of its colour; a mesh without the attribute
    reads 0, named."""
    from shaderdemo_addon.render.renderer import last_frame_stats

    scene, ob, principled, tex, nodes, links, pixels = grid
    cases.grid_faces(ob, pixels, "Wear")
    attribute = nodes.new("ShaderNodeVertexColor")
    attribute.layer_name = "Wear"
    gltf(nodes, links, principled, attribute)
    look = material_look(ob.active_material)
    assert look.bsdf.maps.attribute == "Wear" and look.batch_attribute == "Wear" and not look.unread
    image = addon.render_image(scene)
    (rows, cols), reference = grid_reference(scene, ob, pixels, GRID_CASES["gltf"][1])
    assert np.abs(image[rows, cols, :3] - reference).max() < GPU_TOLERANCE
    attribute.layer_name = "Missing"
    image = addon.render_image(scene)
    assert any("colour attribute 'Missing'" in w for w in last_frame_stats()["warnings"])
    (rows, cols), reference = grid_reference(scene, ob, np.broadcast_to([0.0, 0.0, 0.0, 1.0], pixels.shape),
                                             GRID_CASES["gltf"][1])
    assert np.abs(image[rows, cols, :3] - reference).max() < GPU_TOLERANCE


def test_an_alpha_map_blends_and_dithers_as_its_chain_says(addon, grid):
    """Alpha from the image's G through a Map Range, Blended over a transparent film: each block's alpha is
    the chain's and its colour the reference's x alpha (premultiplied); Dithered compiles the alpha test;
    a shadowed sun names the shadow the map does not cut."""
    from shaderdemo_addon.effects.lit.surface_variants import may_discard
    from shaderdemo_addon.render.renderer import last_frame_stats

    scene, ob, principled, tex, nodes, links, pixels = grid
    remap = nodes.new("ShaderNodeMapRange")
    remap.inputs["From Min"].default_value, remap.inputs["From Max"].default_value = 0.2, 0.8
    links.new(_separate(nodes, links, tex.outputs["Color"])["Green"], remap.inputs["Value"])
    links.new(remap.outputs["Result"], principled.inputs["Alpha"])
    gltf_roughness = _math(nodes, links, "MULTIPLY", _separate(nodes, links, tex.outputs["Color"])["Blue"], value=0.5)
    links.new(gltf_roughness, principled.inputs["Roughness"])  # one lookup for both inputs
    material = ob.active_material
    material.surface_render_method = "BLENDED"
    scene.render.film_transparent = True
    scene.shaderdemo.use_background_override = False
    look = material_look(material)
    assert look.alpha_mapped and [n for n, _ in look.bsdf.maps.inputs] == ["Roughness", "Alpha"]
    image = addon.render_image(scene)
    alpha = np.clip((pixels[..., 1] - 0.2) / 0.6, 0.0, 1.0)
    rows, cols, texels = cases.block_centres()
    assert np.abs(image[rows, cols, 3] - alpha[texels[:, 0], texels[:, 1]]).max() < 1e-4
    (rows, cols), reference = grid_reference(scene, ob, pixels, lambda t: {"Roughness": 0.5 * t[..., 2]})
    premultiplied = reference * alpha[texels[:, 0], texels[:, 1]][:, None]
    assert np.abs(image[rows, cols, :3] - premultiplied).max() < GPU_TOLERANCE
    material.surface_render_method = "DITHERED"
    assert may_discard(material_look(material))
    spheres.set_case(scene, ob, dict(kind="SUN", metallic=0.0, roughness=0.5))  # a second sun, shadowed
    next(o for o in scene.objects if o.type == "LIGHT" and o.data.use_shadow is False).data.use_shadow = True
    assert np.isfinite(addon.render_image(scene)).all()
    assert any("does not cut its shadow" in w for w in last_frame_stats()["warnings"])


def test_a_node_group_around_the_chain_reads_as_its_contents(addon, grid):
    """The glTF chain (Separate Color, G x 0.9 -> Roughness, B -> Metallic) inside a node group fed by the
    image: the same image as the nodes ungrouped, and the reference's per texel."""
    scene, ob, principled, tex, nodes, links, pixels = grid
    gltf(nodes, links, principled, tex)
    ungrouped = addon.render_image(scene)
    for link in list(principled.inputs["Roughness"].links) + list(principled.inputs["Metallic"].links):
        links.remove(link)
    group = bpy.data.node_groups.new("ORM unpack", "ShaderNodeTree")
    group.interface.new_socket("Color", in_out="INPUT", socket_type="NodeSocketColor")
    for name in ("Roughness", "Metallic"):
        group.interface.new_socket(name, in_out="OUTPUT", socket_type="NodeSocketFloat")
    inside_in, inside_out = group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")
    rgb = _separate(group.nodes, group.links, inside_in.outputs["Color"])
    roughness = _math(group.nodes, group.links, "MULTIPLY", rgb["Green"], value=0.9)
    group.links.new(roughness, inside_out.inputs["Roughness"])
    group.links.new(rgb["Blue"], inside_out.inputs["Metallic"])
    node = nodes.new("ShaderNodeGroup")
    node.node_tree = group
    links.new(tex.outputs["Color"], node.inputs["Color"])
    for name in ("Roughness", "Metallic"):
        links.new(node.outputs[name], principled.inputs[name])
    look = material_look(ob.active_material)
    assert look.bsdf.maps is not None and not look.unread, look.unread
    grouped = addon.render_image(scene)
    assert np.array_equal(grouped, ungrouped)
    (rows, cols), reference = grid_reference(scene, ob, pixels, GRID_CASES["gltf"][1])
    assert np.abs(grouped[rows, cols, :3] - reference).max() < GPU_TOLERANCE


def test_a_constant_input_material_compiles_what_it_did(addon, grid):
    """The map filler is compiled only into the variants of objects with a mapped material: a constant-input
    Principled object's variant has no principled_inputs slot (the same shader as before)."""
    from shaderdemo_addon.render.renderer import last_frame_stats

    scene, ob, principled, tex, nodes, links, pixels = grid
    addon.render_image(scene)
    assert "principled_inputs" not in last_frame_stats()["slot_fillers"]
    gltf(nodes, links, principled, tex)
    addon.render_image(scene)
    assert last_frame_stats()["slot_fillers"]["principled_inputs"] == ["principled_maps"]


def test_several_slots_draw_each_material_as_alone(addon, grid, tmp_path):
    """A square whose left half is the mapped material and right half a constant gold metal (two slots), by
    F12: each half as the square drawn with that material alone."""
    import bmesh

    scene, ob, principled, tex, nodes, links, pixels = grid
    gltf(nodes, links, principled, tex)
    mapped_alone = addon.render_image(scene)
    gold, _, _, gold_principled, _ = material_cases.node_material("Gold slot")
    gold_principled.inputs["Base Color"].default_value = spheres.GOLD
    gold_principled.inputs["Metallic"].default_value = 1.0
    gold_principled.inputs["Roughness"].default_value = 0.3
    gold_principled.inputs["Specular IOR Level"].default_value = 0.5
    mesh = ob.data
    mapped_material = mesh.materials[0]
    mesh.materials[0] = gold
    gold_alone = addon.render_image(scene)
    mesh.materials[0] = mapped_material
    mesh.materials.append(gold)
    bm = bmesh.new()
    bm.from_mesh(mesh)
    bmesh.ops.bisect_plane(bm, geom=bm.verts[:] + bm.edges[:] + bm.faces[:], plane_co=(0.0, 0.0, 0.0),
                           plane_no=(1.0, 0.0, 0.0))
    for face in bm.faces:
        face.material_index = 1 if face.calc_center_median().x > 0.0 else 0
    bm.to_mesh(mesh)
    bm.free()
    both = render_to_exr(scene, tmp_path / "slots.exr")
    half = spheres.SIZE // 2
    assert np.allclose(both[:, :half - 1], mapped_alone[:, :half - 1], atol=1e-5)
    assert np.allclose(both[:, half + 1:], gold_alone[:, half + 1:], atol=1e-5)


def test_nan_and_infinite_node_constants_never_reach_the_image(addon, grid):
    """Math, Map Range and Mix constants of NaN and +-inf in a mapped chain: the frame is finite and the
    inputs are their socket's fallback or limit."""
    scene, ob, principled, tex, nodes, links, pixels = grid
    rgb = _separate(nodes, links, tex.outputs["Color"])
    links.new(_math(nodes, links, "MULTIPLY", rgb["Red"], value=float("nan")), principled.inputs["Roughness"])
    remap = nodes.new("ShaderNodeMapRange")
    remap.inputs["To Max"].default_value = float("inf")
    links.new(rgb["Green"], remap.inputs["Value"])
    links.new(remap.outputs["Result"], principled.inputs["Metallic"])
    mix = nodes.new("ShaderNodeMix")
    mix.data_type = "FLOAT"
    mix.inputs[0].default_value, mix.inputs[3].default_value = 0.5, float("-inf")
    links.new(rgb["Blue"], mix.inputs[2])
    links.new(mix.outputs[0], principled.inputs["Specular IOR Level"])
    look = material_look(ob.active_material)
    table = look.bsdf.maps.table(look.bsdf.ior)
    assert np.isfinite(table).all() and np.allclose(table[1, 1:, 0], 0.5)  # NaN roughness: the socket's 0.5
    image = addon.render_image(scene)
    assert np.isfinite(image).all() and image.min() >= 0.0


EEVEE = json.loads((TESTS / "data" / "eevee_principled_textures.json").read_text())
EEVEE_ROWS = {row["case"]: row for row in EEVEE["rows"]}
EEVEE_SLACK = 0.002  # mean |ours - EEVEE| may exceed what was measured by this (a render's rounding)


@pytest.fixture
def map_sphere(scene):
    ob = cases.build_sphere(scene)
    scene.shaderdemo.sampling.property_unset("render_samples")  # the benchmark's: the default
    return scene, ob


@pytest.mark.parametrize("name", list(cases.CASES))
def test_f12_matches_eevee(addon, map_sphere, tmp_path, name):
    """F12 (write_still) of each case against EEVEE's stored image: the mean |ours - EEVEE| over the disc
    within what the benchmark measured (+ EEVEE_SLACK) and under 30 % of what the map changes in
    EEVEE's image (so the map is read: drawing the socket's constant, as before, is that far off)."""
    scene, ob = map_sphere
    cases.set_maps(ob, name)
    cases.set_base(ob, name)
    ours = render_to_exr(scene, tmp_path / "maps.exr")
    eevee = np.load(TESTS / "data" / "eevee_principled_textures.npz")[name]
    inner, _, _ = spheres.discs()
    error = float(np.abs(ours[..., :3] - eevee)[inner].mean())
    row = EEVEE_ROWS[name]
    assert error <= row["ours_vs_eevee"] + EEVEE_SLACK, (error, row["ours_vs_eevee"])
    assert error < 0.3 * row["map_difference"], (error, row["map_difference"])
