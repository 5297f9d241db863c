"""Principled inputs from images, as users and the glTF importer build them: the Principled sphere of
principled_cases (a sun and a dim uniform World) whose Metallic / Roughness / Specular IOR Level come from a
generated 8-bit Non-Color image through a node chain; and a flat grid of texels (Closest) under the same
light, whose every texel's colour the float64 reference gives.

Shared by benchmarks/eevee_principled_textures.py (EEVEE's images, once, into
tests/data/eevee_principled_textures.npz / .json) and tests/effects/test_principled_maps.py.
"""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from . import principled_cases as sphere_cases

TEXELS = 32  # the generated images' size
WORLD = (0.1, 0.1, 0.1)
GRID = 8  # the flat grid's texels a side (Closest: blocks of SIZE / GRID pixels)


def orm_pixels(size: int = TEXELS) -> np.ndarray:
    """(size, size, 4) an ORM image as glTF stores it: R occlusion, G roughness (a ramp along u), B metallic
    (bands along v), quantised to 8 bits."""
    u = (np.arange(size) + 0.5) / size
    rgba = np.ones((size, size, 4))
    rgba[..., 0] = 1.0
    rgba[..., 1] = 0.05 + 0.9 * u[None, :]
    rgba[..., 2] = (np.floor(u * 4)[:, None] % 2) * np.ones((1, size))
    return np.round(rgba * 255.0) / 255.0


def gray_pixels(size: int = TEXELS) -> np.ndarray:
    """(size, size, 4) a grey ramp along u with a ripple along v, 8 bits."""
    u = (np.arange(size) + 0.5) / size
    g = np.clip(u[None, :] * 0.8 + 0.1 + 0.1 * np.sin(2 * np.pi * 3 * u)[:, None], 0.0, 1.0)
    return np.round(np.dstack([g, g, g, np.ones_like(g)]) * 255.0) / 255.0


def new_image(name: str, pixels: np.ndarray):
    image = bpy.data.images.get(name)
    if image is None:
        image = bpy.data.images.new(name, pixels.shape[1], pixels.shape[0], alpha=True, float_buffer=False)
        image.colorspace_settings.name = "Non-Color"
        image.pixels.foreach_set(np.ascontiguousarray(pixels, np.float32).ravel())
        image.pack()
    return image


def image_node(nodes, image, interpolation: str = "Linear"):
    node = nodes.new("ShaderNodeTexImage")
    node.image, node.interpolation = image, interpolation
    return node


def gltf_orm(nodes, links, principled, image, roughness_factor: float = 0.9):
    """As io_import_scene_gltf2 builds metallicRoughnessTexture: a UV Map node into the Image Texture, a
    Separate Color, G (x the roughness factor, a Math Multiply) into Roughness, B into Metallic."""
    uv = nodes.new("ShaderNodeUVMap")
    uv.uv_map = "UVMap"
    tex = image_node(nodes, image)
    links.new(uv.outputs["UV"], tex.inputs["Vector"])
    separate = nodes.new("ShaderNodeSeparateColor")
    links.new(tex.outputs["Color"], separate.inputs["Color"])
    factor = nodes.new("ShaderNodeMath")
    factor.operation = "MULTIPLY"
    links.new(separate.outputs["Green"], factor.inputs[0])
    factor.inputs[1].default_value = roughness_factor
    links.new(factor.outputs[0], principled.inputs["Roughness"])
    links.new(separate.outputs["Blue"], principled.inputs["Metallic"])


def roughness_ramp(nodes, links, principled, image):
    """A Non-Color roughness map through a linear ColorRamp of three stops."""
    tex = image_node(nodes, image)
    ramp = nodes.new("ShaderNodeValToRGB")
    elements = ramp.color_ramp.elements
    elements[0].position, elements[0].color = 0.2, (0.05, 0.05, 0.05, 1.0)
    elements[1].position, elements[1].color = 0.9, (0.9, 0.9, 0.9, 1.0)
    middle = elements.new(0.5)
    middle.color = (0.3, 0.3, 0.3, 1.0)
    links.new(tex.outputs["Color"], ramp.inputs["Fac"])
    links.new(ramp.outputs["Color"], principled.inputs["Roughness"])


def metallic_mask(nodes, links, principled, image):
    """A metallic mask (the ORM image's B bands) straight into Metallic, through Separate XYZ."""
    tex = image_node(nodes, image)
    separate = nodes.new("ShaderNodeSeparateXYZ")
    links.new(tex.outputs["Color"], separate.inputs["Vector"])
    links.new(separate.outputs["Z"], principled.inputs["Metallic"])


def specular_map(nodes, links, principled, image):
    """A grey map through Map Range (0.1..0.9 -> 0..1, clamped) and Invert into Specular IOR Level."""
    tex = image_node(nodes, image)
    invert = nodes.new("ShaderNodeInvert")
    links.new(tex.outputs["Color"], invert.inputs["Color"])
    remap = nodes.new("ShaderNodeMapRange")
    remap.inputs["From Min"].default_value, remap.inputs["From Max"].default_value = 0.1, 0.9
    links.new(invert.outputs["Color"], remap.inputs["Value"])
    links.new(remap.outputs["Result"], principled.inputs["Specular IOR Level"])


def alpha_map(nodes, links, principled, image):
    """An opacity map (a grey image's Color, its luminance) through a Map Range (0.2..0.8 -> 0..1) into
    Alpha, beside the constant base colour; the material Blended, its nearest surface only (Show Backface
    off: a depth pre-pass in both renderers), as ours draws Dithered with one sample's dither."""
    tex = image_node(nodes, image)
    remap = nodes.new("ShaderNodeMapRange")
    remap.inputs["From Min"].default_value, remap.inputs["From Max"].default_value = 0.2, 0.8
    links.new(tex.outputs["Color"], remap.inputs["Value"])
    links.new(remap.outputs["Result"], principled.inputs["Alpha"])


CASES = {  # name -> (builder, image pixels, base colour, the Roughness socket's own value)
    "gltf orm": (gltf_orm, orm_pixels, sphere_cases.GOLD, 0.5),
    "roughness ramp": (roughness_ramp, gray_pixels, sphere_cases.GREY, 0.5),
    "metallic mask": (metallic_mask, orm_pixels, sphere_cases.GOLD, 0.5),
    "specular level map": (specular_map, gray_pixels, sphere_cases.GREY, 0.25),
    "alpha map": (alpha_map, gray_pixels, sphere_cases.GREY, 0.5),
}


def build_sphere(scene):
    """The Principled sphere (principled_cases.build, with a UV map 'UVMap' as Add > UV Sphere makes) lit by
    its sun and a dim uniform World."""
    ob = sphere_cases.build(scene)
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_uvsphere(bm, u_segments=128, v_segments=64, radius=1.0, calc_uvs=True)
    for face in bm.faces:
        face.smooth = True
    bm.to_mesh(ob.data)
    bm.free()
    sphere_cases.set_case(scene, ob, dict(kind="SUN", metallic=0.0, roughness=0.5))
    sphere_cases.set_world(scene, WORLD)
    return ob


def set_maps(ob, name: str | None) -> None:
    """The sphere's material with case `name`'s maps (None: its constant inputs, no image nodes)."""
    material = ob.active_material
    nodes, links = material.node_tree.nodes, material.node_tree.links
    for node in [n for n in nodes if n.type not in {"BSDF_PRINCIPLED", "OUTPUT_MATERIAL"}]:
        nodes.remove(node)
    principled = sphere_cases.principled_node(ob)
    if name is None:
        material.surface_render_method, material.use_transparency_overlap = "DITHERED", True
        return
    build, pixels, _, _ = CASES[name]
    material.surface_render_method = "BLENDED" if build is alpha_map else "DITHERED"
    material.use_transparency_overlap = build is not alpha_map
    build(nodes, links, principled, new_image(f"Map {pixels.__name__}", pixels()))


def set_base(ob, name: str) -> None:
    """Case `name`'s base colour and Roughness socket value (the map's or not)."""
    principled = sphere_cases.principled_node(ob)
    principled.inputs["Base Color"].default_value = CASES[name][2]
    principled.inputs["Roughness"].default_value = CASES[name][3]


def build_grid(scene, pixels: np.ndarray):
    """The Principled sphere's scene with a flat square instead, filling the camera (UVs 0..1 across it),
    facing up under the sun; its material's image: `pixels` (GRID x GRID, Closest). Returns (object, the
    Principled node, the image node, the node tree's nodes and links)."""
    ob = build_sphere(scene)
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=sphere_cases.SCALE / 2.0, calc_uvs=True)
    bm.to_mesh(ob.data)
    bm.free()
    set_maps(ob, None)
    tree = ob.active_material.node_tree
    image = bpy.data.images.new("Grid texels", GRID, GRID, alpha=True, float_buffer=False)
    image.colorspace_settings.name = "Non-Color"
    image.pixels.foreach_set(np.ascontiguousarray(pixels, np.float32).ravel())
    image.pack()
    return ob, sphere_cases.principled_node(ob), image_node(tree.nodes, image, "Closest"), tree.nodes, tree.links


def grid_pixels(seed: int = 7) -> np.ndarray:
    """(GRID, GRID, 4) 8-bit texels, row 0 at the bottom: random, with 0 and 1 in every channel somewhere."""
    rng = np.random.default_rng(seed)
    rgba = np.round(rng.uniform(0.0, 1.0, (GRID, GRID, 4)) * 255.0) / 255.0
    rgba[0, 0], rgba[0, 1], rgba[-1, -1] = (0.0, 0.0, 0.0, 0.0), (1.0, 1.0, 1.0, 1.0), (0.0, 1.0, 0.0, 1.0)
    return rgba


def block_centres(size: int = sphere_cases.SIZE) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rows, columns, texel (j, i)) of the pixels inside each texel's block, a pixel in from its edges (row 0
    of the image at the top: v = 1 there)."""
    step = size // GRID
    rows, cols, texels = [], [], []
    for j in range(GRID):
        for i in range(GRID):
            top = size - (j + 1) * step
            for r in range(top + 1, top + step - 1):
                for c in range(i * step + 1, (i + 1) * step - 1):
                    rows.append(r), cols.append(c), texels.append((j, i))
    return np.array(rows), np.array(cols), np.array(texels)


def grid_faces(ob, pixels: np.ndarray, attribute: str) -> None:
    """The flat square split into GRID x GRID faces, with a corner colour attribute `attribute` of each face's
    texel (`pixels`, row 0 at the bottom)."""
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    bmesh.ops.create_grid(bm, x_segments=GRID, y_segments=GRID, size=sphere_cases.SCALE / 2.0, calc_uvs=True)
    colors = bm.loops.layers.float_color.new(attribute)
    half = sphere_cases.SCALE / 2.0
    for face in bm.faces:
        centre = face.calc_center_median()
        i = min(int((centre.x + half) / (2 * half) * GRID), GRID - 1)
        j = min(int((centre.y + half) / (2 * half) * GRID), GRID - 1)
        for loop in face.loops:
            loop[colors] = tuple(float(c) for c in pixels[j, i])
    bm.to_mesh(ob.data)
    bm.free()
