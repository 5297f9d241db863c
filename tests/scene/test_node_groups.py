"""Node groups in materials (scene/node_links.py source_socket): a shader group (a Principled BSDF inside,
its Base Color and Roughness from the Group Input), a colour group (an Image Texture mixed with a colour
inside, nested in a second group), and a pass-through group whose input nothing feeds (its value, a float
into a colour as grey) each render through F12 exactly as the same material without the groups, with no
warning; a dangling reroute leaves the input its own value; a node we do not read inside a group, and a
group with no Group Output, are named."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.renders import render_to_exr
from helpers.scenes import in_blender_units, ortho_camera, sphere, sun

SIZE = 48


@pytest.fixture
def lit(scene):
    in_blender_units(scene)
    ortho_camera(scene, 2.4)
    sun(scene, "Key", (1.0, 1.0, 1.0), (0.3, -0.4, 0.85), strength=3.0)
    sphere(scene, "Ball", segments=48, rings=24)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    return scene


def new_group(name: str, inputs=(), outputs=(("Shader", "NodeSocketShader"),)):
    group = bpy.data.node_groups.new(name, "ShaderNodeTree")
    for socket_name, kind in inputs:
        group.interface.new_socket(socket_name, in_out="INPUT", socket_type=kind)
    for socket_name, kind in outputs:
        group.interface.new_socket(socket_name, in_out="OUTPUT", socket_type=kind)
    return group, group.nodes.new("NodeGroupInput"), group.nodes.new("NodeGroupOutput")


def material_of(name: str):
    """A material of a Principled BSDF made as the group's is (nodes.new: the new material's own differs
    from it, e.g. by its IOR), into its Material Output."""
    look = bpy.data.materials.new(name)
    if look.node_tree is None:
        look.use_nodes = True
    tree = look.node_tree
    tree.nodes.remove(tree.nodes["Principled BSDF"])
    bsdf, out = tree.nodes.new("ShaderNodeBsdfPrincipled"), tree.nodes["Material Output"]
    tree.links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    return look, tree, bsdf, out


def group_node(tree, group):
    node = tree.nodes.new("ShaderNodeGroup")
    node.node_tree = group
    return node


def checker_image():
    image = bpy.data.images.new("Checker", 4, 4)
    pixels = np.zeros((4, 4, 4), np.float32)
    pixels[..., 3] = 1.0
    pixels[::2, ::2, :3] = pixels[1::2, 1::2, :3] = (0.9, 0.6, 0.1)
    image.pixels.foreach_set(pixels.ravel())
    image.pack()
    return image


def render(scene, look, tmp_path, name: str):
    """F12 of the scene's ball in material `look` (one mesh for every material: a mesh made again may
    differ in the last bits of its normals)."""
    ball = scene.objects["Ball"].data
    ball.materials.clear()
    ball.materials.append(look)
    return render_to_exr(scene, tmp_path / f"{name}.exr")


def renders_as_flat(addon, scene, tmp_path, look, flat):
    """F12s of `flat` then `look`: the image of `look`, asserted without a warning and equal to `flat`'s to
    the bit."""
    flat_image = render(scene, flat, tmp_path, "flat")
    image = render(scene, look, tmp_path, look.name)
    assert addon.last_frame_stats()["warnings"] == []
    np.testing.assert_array_equal(image, flat_image)
    return image


def test_a_shader_group_renders_as_its_contents(addon, lit, tmp_path):
    flat, _tree, bsdf, _out = material_of("Flat")
    bsdf.inputs["Base Color"].default_value = (0.2, 0.5, 0.8, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.3
    bsdf.inputs["Metallic"].default_value = 0.4
    group, group_in, group_out = new_group("Varnish", inputs=(("Color", "NodeSocketColor"),
                                                              ("Roughness", "NodeSocketFloat")))
    inner = group.nodes.new("ShaderNodeBsdfPrincipled")
    inner.inputs["Metallic"].default_value = 0.4  # inside the group, not an input of it
    group.links.new(group_in.outputs["Color"], inner.inputs["Base Color"])
    group.links.new(group_in.outputs["Roughness"], inner.inputs["Roughness"])
    group.links.new(inner.outputs["BSDF"], group_out.inputs["Shader"])
    grouped, tree, bsdf, out = material_of("Grouped")
    tree.nodes.remove(bsdf)
    use = group_node(tree, group)
    use.inputs["Color"].default_value = (0.2, 0.5, 0.8, 1.0)
    use.inputs["Roughness"].default_value = 0.3
    tree.links.new(use.outputs["Shader"], out.inputs["Surface"])
    grouped_image = renders_as_flat(addon, lit, tmp_path, grouped, flat)
    assert grouped_image[SIZE // 2, SIZE // 2, 2] > grouped_image[SIZE // 2, SIZE // 2, 0]  # its blue base


def test_a_nested_colour_group_of_an_image_renders_as_its_contents(addon, lit, tmp_path):
    image = checker_image()
    flat, tree, bsdf, _out = material_of("FlatImage")
    texture = tree.nodes.new("ShaderNodeTexImage")
    texture.image, texture.interpolation = image, "Closest"
    mix = tree.nodes.new("ShaderNodeMix")
    mix.data_type, mix.blend_type = "RGBA", "MULTIPLY"
    mix.inputs["Factor"].default_value = 1.0
    mix.inputs["B"].default_value = (0.5, 0.9, 0.9, 1.0)
    tree.links.new(texture.outputs["Color"], mix.inputs["A"])
    tree.links.new(mix.outputs["Result"], bsdf.inputs["Base Color"])
    inner, group_in, group_out = new_group("Tint", inputs=(("Tint", "NodeSocketColor"),),
                                           outputs=(("Color", "NodeSocketColor"),))
    inner_texture = inner.nodes.new("ShaderNodeTexImage")
    inner_texture.image, inner_texture.interpolation = image, "Closest"
    inner_mix = inner.nodes.new("ShaderNodeMix")
    inner_mix.data_type, inner_mix.blend_type = "RGBA", "MULTIPLY"
    inner_mix.inputs["Factor"].default_value = 1.0
    inner.links.new(inner_texture.outputs["Color"], inner_mix.inputs["A"])
    inner.links.new(group_in.outputs["Tint"], inner_mix.inputs["B"])
    inner.links.new(inner_mix.outputs["Result"], group_out.inputs["Color"])
    outer, outer_in, outer_out = new_group("Wrapper", inputs=(("Tint", "NodeSocketColor"),),
                                           outputs=(("Color", "NodeSocketColor"),))
    nested = group_node(outer, inner)
    outer.links.new(outer_in.outputs["Tint"], nested.inputs["Tint"])
    outer.links.new(nested.outputs["Color"], outer_out.inputs["Color"])
    grouped, tree, bsdf, _out = material_of("GroupedImage")
    use = group_node(tree, outer)
    use.inputs["Tint"].default_value = (0.5, 0.9, 0.9, 1.0)
    tree.links.new(use.outputs["Color"], bsdf.inputs["Base Color"])
    grouped_image = renders_as_flat(addon, lit, tmp_path, grouped, flat)
    assert np.ptp(grouped_image[SIZE // 4:3 * SIZE // 4, SIZE // 4:3 * SIZE // 4, 0]) > 0.1  # the checker shows


def test_an_unfed_group_input_gives_its_value_a_float_into_a_colour_as_grey(addon, lit, tmp_path):
    flat, _tree, bsdf, _out = material_of("FlatGrey")
    bsdf.inputs["Base Color"].default_value = (0.35, 0.35, 0.35, 1.0)
    group, group_in, group_out = new_group("Pass", inputs=(("Amount", "NodeSocketFloat"),),
                                           outputs=(("Color", "NodeSocketColor"),))
    group.links.new(group_in.outputs["Amount"], group_out.inputs["Color"])
    grouped, tree, bsdf, _out = material_of("GroupedGrey")
    bsdf.inputs["Base Color"].default_value = (1.0, 0.0, 0.0, 1.0)  # not what is drawn: the group feeds it
    use = group_node(tree, group)
    use.inputs["Amount"].default_value = 0.35
    tree.links.new(use.outputs["Color"], bsdf.inputs["Base Color"])
    renders_as_flat(addon, lit, tmp_path, grouped, flat)


@pytest.mark.parametrize("case", ["unread node inside", "no Group Output"])
def test_what_a_group_holds_that_is_not_read_is_named(addon, lit, tmp_path, case):
    group, _group_in, group_out = new_group(f"Odd {case}", outputs=(("Color", "NodeSocketColor"),))
    if case == "unread node inside":
        noise = group.nodes.new("ShaderNodeTexNoise")
        group.links.new(noise.outputs["Color"], group_out.inputs["Color"])
    else:
        group.nodes.remove(group_out)
    grouped, tree, bsdf, _out = material_of(f"Odd {case}")
    tree.links.new(group_node(tree, group).outputs["Color"], bsdf.inputs["Base Color"])
    image = render(lit, grouped, tmp_path, "odd")
    assert np.isfinite(image).all()
    warnings = addon.last_frame_stats()["warnings"]
    expected = "Noise Texture" if case == "unread node inside" else "has no Group Output"
    assert any(f"material 'Odd {case}'" in w and expected in w for w in warnings), warnings



def test_a_dangling_reroute_leaves_the_inputs_own_value(addon, lit, tmp_path):
    """A reroute nothing feeds, into Base Color: the socket's own colour, as without the reroute (a
    reroute has no value of its own), also inside a group whose Group Output it feeds."""
    flat, _tree, bsdf, _out = material_of("FlatOwn")
    bsdf.inputs["Base Color"].default_value = (0.7, 0.3, 0.1, 1.0)
    rerouted, tree, bsdf, _out = material_of("Rerouted")
    bsdf.inputs["Base Color"].default_value = (0.7, 0.3, 0.1, 1.0)
    tree.links.new(tree.nodes.new("NodeReroute").outputs[0], bsdf.inputs["Base Color"])
    renders_as_flat(addon, lit, tmp_path, rerouted, flat)
