"""The alpha-shadow cases: a 1 m card (hidden from the camera) 1 m over a floor, a hard sun straight
above, an orthographic camera straight down inside the card's shadow; the card's material an alpha
checker image (Closest), or a constant alpha of 0.5, Dithered or Blended, with Transparent Shadows on or
off. Shared by benchmarks/eevee_soft_shadows.py (EEVEE's values into tests/data/) and
tests/effects/test_alpha_shadows.py. The value of a case is the floor's mean visibility (its light with
the card casting over without)."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from .scenes import bmesh_object

SIZE = (32, 32)
VIEW = 0.8
CHECKER = 8  # texels a side of the alpha checker
# name -> (alpha source, render method, transparent shadows)
CASES = {"checker": ("CHECKER", "DITHERED", True), "half dithered": (0.5, "DITHERED", True),
         "half blended": (0.5, "BLENDED", True), "checker, transparent shadows off": ("CHECKER", "DITHERED", False)}


def _checker_image():
    image = bpy.data.images.get("AlphaChecker")
    if image is None:
        image = bpy.data.images.new("AlphaChecker", CHECKER, CHECKER, alpha=True, float_buffer=True)
        image.colorspace_settings.name = "Non-Color"
        cells = (np.add.outer(np.arange(CHECKER), np.arange(CHECKER)) % 2).astype(np.float32)
        pixels = np.ones((CHECKER, CHECKER, 4), np.float32)
        pixels[..., 3] = cells
        image.pixels.foreach_set(pixels.ravel())
        image.pack()
    return image


def card_material(name: str, case):
    alpha, method, transparent = case
    material = bpy.data.materials.new(name)
    if material.node_tree is None or not material.node_tree.nodes:
        material.use_nodes = True
    tree = material.node_tree
    principled = tree.nodes["Principled BSDF"]
    if alpha == "CHECKER":
        node = tree.nodes.new("ShaderNodeTexImage")
        node.image, node.interpolation = _checker_image(), "Closest"
        tree.links.new(node.outputs["Alpha"], principled.inputs["Alpha"])
    else:
        principled.inputs["Alpha"].default_value = alpha
    material.surface_render_method = method
    material.use_transparent_shadow = transparent
    return material


def build(scene, name: str):
    """The case `name` of CASES in `scene` (empty, no World); returns the card."""
    bmesh_object(scene, "Floor", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=5.0))

    def card_grid(bm):
        bm.loops.layers.uv.new("UVMap")  # calc_uvs fills a layer that exists
        bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=0.5, calc_uvs=True)

    card = bmesh_object(scene, "Card", card_grid, (0.0, 0.0, 1.0))
    card.data.materials.append(card_material(f"Card {name}", CASES[name]))
    card.visible_camera = False
    light = bpy.data.lights.new("Sun", "SUN")
    light.use_shadow, light.angle, light.energy = True, 0.0, 3.0
    scene.collection.objects.link(bpy.data.objects.new("Sun", light))
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.type, camera.data.ortho_scale = "ORTHO", VIEW
    camera.location.z = 10.0
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    return card


def visibility(render, scene, card) -> float:
    """The floor's mean visibility under the card: render(scene) -> (H, W, 4)."""
    with_shadow = render(scene)[..., :3].mean()
    card.visible_shadow = False
    try:
        without = render(scene)[..., :3].mean()
    finally:
        card.visible_shadow = True
    return float(with_shadow / max(without, 1e-12))
