"""Node-material cases a user builds: one plane filling an orthographic view, lit by a white sun of
strength pi straight above (Blender's units: a diffuse albedo renders as itself), a black World,
the Standard view transform. Shared by benchmarks/eevee_materials.py (which renders them with EEVEE
once and prints the numbers) and tests/scene/test_materials.py (which holds them and renders with ours).

Each case builds its material from `bpy.data.materials.new` + node tree (Principled defaults the
user changed: roughness 1 and Specular IOR Level 0 where a lit colour is compared, so the diffuse
Lambert term is all EEVEE adds) and names the pixels it reads: the mean of the whole image, or of
the centres of a 4x4 grid of blocks (one texel each of the 4x4 test image, UVs 0..UV_SCALE).
"""

from __future__ import annotations

import math

import bpy
import numpy as np
from .scenes import black_world, link, ortho_camera

SIZE = 32  # pixels a side; a grid block is 8x8 pixels
GRID = 4
TEXELS = np.array([[(r / 3.0, g / 3.0, 0.25 + 0.5 * ((r + g) % 2), 1.0) for r in range(GRID)]
                   for g in range(GRID)], dtype=np.float32)  # rows bottom-up: texel (x=r, y=g)


def grid_means(image: np.ndarray) -> np.ndarray:
    """(GRID, GRID, 4) means of the central 2x2 pixels of each block, rows bottom-up (image row 0 top)."""
    block = SIZE // GRID
    out = np.zeros((GRID, GRID, image.shape[2]))
    for gy in range(GRID):
        for gx in range(GRID):
            top = SIZE - (gy + 1) * block + block // 2 - 1
            left = gx * block + block // 2 - 1
            out[gy, gx] = image[top:top + 2, left:left + 2].reshape(-1, image.shape[2]).mean(axis=0)
    return out


def base_scene(scene, uv_scale: float = 1.0) -> bpy.types.Object:
    """The 2 m plane at z = 0 (UVs 0..uv_scale), the camera, the sun, the black World; the plane returned."""
    mesh = bpy.data.meshes.new("MaterialPlane")
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new(name="UVMap")
    uv.uv.foreach_set("vector", np.array([0, 0, 1, 0, 1, 1, 0, 1], np.float32) * uv_scale)
    plane = link(scene, "MaterialPlane", mesh)
    ortho_camera(scene, 2.0, (0.0, 0.0, 2.0))
    sun = bpy.data.lights.new("MaterialSun", "SUN")
    sun.energy, sun.use_shadow, sun.specular_factor = math.pi, False, 0.0
    link(scene, "MaterialSun", sun)
    render = scene.render
    render.resolution_x = render.resolution_y = SIZE
    render.resolution_percentage = 100
    render.filter_size = 0.0
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    black_world(scene, "MaterialBlack")
    if hasattr(scene, "shaderdemo"):
        scene.shaderdemo.light_units = "BLENDER"
        scene.shaderdemo.use_background_override = False
    return plane


def node_material(name: str):
    """A new material with its node tree (4.x: use_nodes), as a user makes one; (material, nodes, links,
    the Principled BSDF, the Material Output)."""
    material = bpy.data.materials.new(name)
    if material.node_tree is None or not material.node_tree.nodes:
        material.use_nodes = True
    tree = material.node_tree
    principled = tree.nodes["Principled BSDF"]
    principled.inputs["Roughness"].default_value = 1.0
    principled.inputs["Specular IOR Level"].default_value = 0.0
    return material, tree.nodes, tree.links, principled, tree.nodes["Material Output"]


def test_image(name: str = "MaterialTexels"):
    image = bpy.data.images.get(name)
    if image is None:
        image = bpy.data.images.new(name, GRID, GRID, alpha=True, float_buffer=True)
        image.colorspace_settings.name = "Non-Color"
        image.pixels.foreach_set(TEXELS.ravel())
        image.pack()
    return image


def _image_node(nodes, extension: str = "REPEAT"):
    node = nodes.new("ShaderNodeTexImage")
    node.image, node.interpolation, node.extension = test_image(), "Closest", extension
    return node


def _principled(base=None, **inputs):
    def build(material, nodes, links, principled, output):
        if base is not None:
            principled.inputs["Base Color"].default_value = base
        for name, value in inputs.items():
            principled.inputs[name.replace("_", " ")].default_value = value
    return build


def _shader(kind: str, **inputs):
    def build(material, nodes, links, principled, output):
        node = nodes.new(kind)
        for name, value in inputs.items():
            node.inputs[name].default_value = value
        links.new(node.outputs[0], output.inputs["Surface"])
    return build


def _image(extension: str):
    def build(material, nodes, links, principled, output):
        links.new(_image_node(nodes, extension).outputs["Color"], principled.inputs["Base Color"])
    return build


def _mix_color(blend: str, factor: float, a, b):
    def build(material, nodes, links, principled, output):
        mix = nodes.new("ShaderNodeMix")
        mix.data_type, mix.blend_type = "RGBA", blend
        mix.inputs["Factor"].default_value = factor
        mix.inputs[6].default_value, mix.inputs[7].default_value = a, b
        links.new(mix.outputs[2], principled.inputs["Base Color"])
    return build


def _image_times(color):
    def build(material, nodes, links, principled, output):
        mix = nodes.new("ShaderNodeMix")
        mix.data_type, mix.blend_type = "RGBA", "MULTIPLY"
        mix.inputs["Factor"].default_value = 1.0
        links.new(_image_node(nodes).outputs["Color"], mix.inputs[6])
        mix.inputs[7].default_value = color
        links.new(mix.outputs[2], principled.inputs["Base Color"])
    return build


def _color_node(kind: str, color, **inputs):
    def build(material, nodes, links, principled, output):
        node = nodes.new(kind)
        node.inputs["Color"].default_value = color
        for name, value in inputs.items():
            node.inputs[name].default_value = value
        links.new(node.outputs["Color"], principled.inputs["Base Color"])
    return build


def _mix_shader(factor: float, emission):
    def build(material, nodes, links, principled, output):
        principled.inputs["Base Color"].default_value = (0.8, 0.1, 0.1, 1.0)
        emit = nodes.new("ShaderNodeEmission")
        emit.inputs["Color"].default_value = emission
        mix = nodes.new("ShaderNodeMixShader")
        mix.inputs["Fac"].default_value = factor
        links.new(principled.outputs[0], mix.inputs[1])
        links.new(emit.outputs[0], mix.inputs[2])
        links.new(mix.outputs[0], output.inputs["Surface"])
    return build


def _add_emission(strength: float):
    def build(material, nodes, links, principled, output):
        principled.inputs["Base Color"].default_value = (0.2, 0.4, 0.6, 1.0)
        emit = nodes.new("ShaderNodeEmission")
        emit.inputs["Color"].default_value = (0.5, 0.25, 0.0, 1.0)
        emit.inputs["Strength"].default_value = strength
        add = nodes.new("ShaderNodeAddShader")
        links.new(principled.outputs[0], add.inputs[0])
        links.new(emit.outputs[0], add.inputs[1])
        links.new(add.outputs[0], output.inputs["Surface"])
    return build


POINT_COLORS = np.array([(0.1, 0.63, 0.21, 1.0), (0.9, 0.2, 0.1, 1.0), (0.2, 0.3, 0.9, 1.0), (0.7, 0.7, 0.1, 1.0)],
                        np.float32)  # the plane's corners (-1,-1), (1,-1), (1,1), (-1,1)


def _color_attribute(domain: str, kind: str, name: str, named: bool):
    """A colour attribute on the plane (set by build_case), read by a Color Attribute node (named or
    the default) or an Attribute node."""
    def build(material, nodes, links, principled, output):
        if kind == "ShaderNodeVertexColor":
            node = nodes.new(kind)
            node.layer_name = name if named else ""
        else:
            node = nodes.new(kind)
            node.attribute_name = name
        links.new(node.outputs["Color"], principled.inputs["Base Color"])
    build.color_attribute = (domain, name)
    return build


# name -> (build(material, nodes, links, principled, output), UV scale, what is read: 'mean' or 'grid')
CASES = {
    "principled base color": (_principled((0.8, 0.1, 0.1, 1.0)), 1.0, "mean"),
    "principled emission": (_principled((0.0, 0.0, 0.0, 1.0), Emission_Color=(1.0, 0.5, 0.0, 1.0),
                                        Emission_Strength=2.0), 1.0, "mean"),
    "diffuse bsdf": (_shader("ShaderNodeBsdfDiffuse", Color=(0.2, 0.5, 0.7, 1.0)), 1.0, "mean"),
    "emission shader": (_shader("ShaderNodeEmission", Color=(0.0, 1.0, 0.5, 1.0), Strength=1.0), 1.0, "mean"),
    "background shader": (_shader("ShaderNodeBackground", Color=(0.3, 0.2, 0.1, 1.0), Strength=2.0), 1.0, "mean"),
    "mix shader principled + emission": (_mix_shader(0.25, (0.0, 0.0, 1.0, 1.0)), 1.0, "mean"),
    "add shader principled + emission": (_add_emission(2.0), 1.0, "mean"),
    "image texture": (_image("REPEAT"), 1.0, "grid"),
    "image repeat": (_image("REPEAT"), 2.0, "grid"),
    "image extend": (_image("EXTEND"), 2.0, "grid"),
    "image clip": (_image("CLIP"), 2.0, "grid"),
    "image x mix multiply": (_image_times((0.5, 1.0, 0.8, 1.0)), 1.0, "grid"),
    "color attribute (point, default)": (_color_attribute("POINT", "ShaderNodeVertexColor", "Col", False), 1.0,
                                         "grid"),
    "color attribute (corner, named)": (_color_attribute("CORNER", "ShaderNodeVertexColor", "Paint", True), 1.0,
                                        "grid"),
    "attribute node": (_color_attribute("POINT", "ShaderNodeAttribute", "Col", True), 1.0, "grid"),
    "mix color": (_mix_color("MIX", 0.25, (1.0, 0.0, 0.0, 1.0), (0.0, 0.0, 1.0, 1.0)), 1.0, "mean"),
    "mix color multiply": (_mix_color("MULTIPLY", 0.5, (0.8, 0.6, 0.4, 1.0), (0.5, 0.5, 0.5, 1.0)), 1.0, "mean"),
    "invert": (_color_node("ShaderNodeInvert", (0.2, 0.6, 0.9, 1.0), Fac=1.0), 1.0, "mean"),
    "hue saturation": (_color_node("ShaderNodeHueSaturation", (0.8, 0.2, 0.1, 1.0), Hue=0.6, Saturation=0.5,
                                   Value=1.2), 1.0, "mean"),
}


def build_case(scene, name: str):
    """The case's plane and material in `scene` (a new, empty scene)."""
    build, uv_scale, _ = CASES[name]
    plane = base_scene(scene, uv_scale)
    material, nodes, links, principled, output = node_material(f"Case {name}")
    build(material, nodes, links, principled, output)
    plane.data.materials.append(material)
    if hasattr(build, "color_attribute"):
        domain, attribute = build.color_attribute
        mesh = plane.data
        if domain == "POINT":
            mesh.color_attributes.new(attribute, "FLOAT_COLOR", "POINT").data.foreach_set("color", POINT_COLORS.ravel())
        else:  # a byte colour per corner: the corners of vertex i get POINT_COLORS[(i + 1) % 4]
            corners = np.empty(len(mesh.loops), np.int32)
            mesh.loops.foreach_get("vertex_index", corners)
            colors = POINT_COLORS[(corners + 1) % 4]
            mesh.color_attributes.new("Other", "FLOAT_COLOR", "POINT")  # not the one the node names
            mesh.color_attributes.new(attribute, "BYTE_COLOR", "CORNER").data.foreach_set("color", colors.ravel())
    return plane, material


def blended_scene(scene, alpha: float = 0.3, method: str = "BLENDED"):
    """A red plane of `alpha` (Principled, this render method) 0.5 m above a green opaque one
    covering the right half of the view: the left half shows the red over the film."""
    plane = base_scene(scene)
    red, _, _, principled, _ = node_material("Glass red")
    principled.inputs["Base Color"].default_value = (1.0, 0.0, 0.0, 1.0)
    principled.inputs["Alpha"].default_value = alpha
    red.surface_render_method = method
    plane.data.materials.append(red)
    plane.location.z = 0.5
    mesh = bpy.data.meshes.new("GreenHalf")
    mesh.from_pydata([(0, -1, 0), (1, -1, 0), (1, 1, 0), (0, 1, 0)], [], [(0, 1, 2, 3)])
    green, _, _, principled, _ = node_material("Opaque green")
    principled.inputs["Base Color"].default_value = (0.0, 1.0, 0.0, 1.0)
    mesh.materials.append(green)
    scene.collection.objects.link(bpy.data.objects.new("GreenHalf", mesh))
    scene.render.film_transparent = True
    return plane
