"""The render passes in the compositor, as a user uses them: node trees reading the Render Layers
node's light groups, Mist, Object Index and Outline, rendered by F12 (`bpy.ops.render.render(write_still=True)`),
equal the same arithmetic done in numpy on the passes of the multilayer EXR the same scene writes
without the compositor. The trees are built with core/compat.py (5.0's compositing node group, 4.x's
scene node tree)."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.exr import layer_passes
from helpers.renders import f12, multilayer_exr, render_to_exr
from helpers.scenes import cube, ortho_camera, sphere, sun

from shaderdemo_addon.core import compat

TOLERANCE = 1e-4  # float32 passes through float32 compositing (CPU): rounding only
FOG = (0.9, 0.8, 0.7, 1.0)
MIST = (8.5, 2.0)  # start, depth (linear): the sphere's front at 9, its rim at 10 from the camera


def lit_scene(scene, samples: int):
    """A sphere in front of a cube lit by a warm key sun (group "key") and a cool fill (group "fill"),
    a World whose Mist spans the sphere; the view layer asks for its light groups and Mist."""
    ortho_camera(scene, 3.0)
    scene.render.resolution_x, scene.render.resolution_y = 64, 48
    scene.shaderdemo.sampling.render_samples = samples
    sphere(scene, "Ball", radius=1.0, segments=48, rings=24, color=(0.8, 0.7, 0.6, 1.0)).pass_index = 1
    back = cube(scene, "Back", size=2.0, color=(0.5, 0.6, 0.5, 1.0))
    back.location = (1.2, 0.6, -1.5)
    key = sun(scene, "Key", (1.0, 0.8, 0.6), (1.0, 1.0, 1.0), 1.2)
    fill = sun(scene, "Fill", (0.3, 0.5, 1.0), (-1.0, -0.3, 0.5), 0.6)
    key.lightgroup, fill.lightgroup = "key", "fill"
    world = bpy.data.worlds.new("MistWorld")
    world.mist_settings.start, world.mist_settings.depth = MIST
    world.mist_settings.falloff = "LINEAR"
    scene.world = world
    layer = scene.view_layers[0]
    for group in ("key", "fill"):
        layer.lightgroups.add(name=group)
    layer.use_pass_mist = True
    return layer


@pytest.fixture
def mist_world():
    """The World made by lit_scene goes with the test."""
    before = set(bpy.data.worlds)
    yield
    bpy.data.batch_remove([w for w in bpy.data.worlds if w not in before])


def passes_of(scene, layer, path) -> dict:
    """The layer's passes from a multilayer EXR written by F12 without the compositor: name -> (H, W, C),
    row 0 at the top."""
    multilayer_exr(scene, path)
    f12(scene, layer, write_still=True)
    return {name: pixels.astype(np.float64) for name, pixels in layer_passes(path, layer.name).items()}


def composited(scene, layer, tmp_path, build) -> tuple[dict, np.ndarray]:
    """The layer's passes (passes_of), then F12's output through the compositor tree that
    build(tree, render_layers_node) wires (it returns the socket of the final image), row 0 at the top."""
    scene.render.use_compositing = True
    scene.render.compositor_device = "CPU"
    passes = passes_of(scene, layer, tmp_path / "passes.exr")
    tree, output, restore = compat.compositor_tree(scene, "passes_test")
    try:
        layers = tree.nodes.new("CompositorNodeRLayers")
        layers.scene, layers.layer = scene, layer.name
        tree.links.new(build(tree, layers), output)
        if hasattr(scene.render.image_settings, "media_type"):  # 5.0: back to one image (render_to_exr's EXR)
            scene.render.image_settings.media_type = "IMAGE"
        image = render_to_exr(scene, tmp_path / "composited.exr", as_active=True)
    finally:
        restore()
    return passes, image[..., :3].astype(np.float64)


def mix(tree, blend: str, factor, a, b):
    """A Mix node of `blend` (compat.compositor_mix): each of factor/a/b a socket to link or a value."""
    node_inputs = compat.compositor_mix(tree, blend)
    for socket, value in zip(node_inputs[1:4], (factor, a, b)):
        if isinstance(value, bpy.types.NodeSocket):
            tree.links.new(value, socket)
        else:
            socket.default_value = value
    return node_inputs[4]


def rebalanced(tree, layers):
    """2 x Combined_key + Combined_fill."""
    key = layers.outputs["Combined_key"]
    return mix(tree, "ADD", 1.0, mix(tree, "ADD", 1.0, key, key), layers.outputs["Combined_fill"])


def rebalance_and_fog(tree, layers):
    """The rebalanced light groups mixed towards FOG by Mist."""
    return mix(tree, "MIX", layers.outputs["Mist"], rebalanced(tree, layers), FOG)


def assert_close(image, expected) -> None:
    error = np.abs(image - expected)
    assert error.max() < TOLERANCE, f"max error {error.max():.2e} at {np.unravel_index(error.argmax(), error.shape)}"


@pytest.mark.parametrize("samples", [1, 4])
def test_a_light_group_rebalance_with_mist_fog_in_the_compositor(addon, scene, tmp_path, mist_world, samples):
    layer = lit_scene(scene, samples)
    passes, image = composited(scene, layer, tmp_path, rebalance_and_fog)
    assert {"Combined", "Combined_key", "Combined_fill", "Mist"} <= set(passes)
    key, fill, mist = (passes[name][..., :3] for name in ("Combined_key", "Combined_fill", "Mist"))
    assert_close(image, (2.0 * key + fill) * (1.0 - mist) + np.asarray(FOG[:3]) * mist)
    # What makes the test mean something: the key is there, the mist varies across the sphere and the
    # image is not the plain Combined.
    ball = mist[..., 0] < 0.99
    assert key[ball].max() > 0.3 and fill[ball].max() > 0.05
    assert mist[ball].min() < 0.3 and mist[ball].max() > 0.6
    assert np.abs(image - passes["Combined"][..., :3]).max() > 0.2


def test_an_object_index_mask_in_the_compositor(addon, scene, tmp_path, mist_world):
    """An ID Mask of the ball's pass index (1) paints FOG over Combined exactly where the ball is."""
    layer = lit_scene(scene, 4)
    layer.use_pass_object_index = True

    def build(tree, layers):
        _, index, mask = compat.compositor_id_mask(tree, 1)
        tree.links.new(layers.outputs["IndexOB"], index)
        return mix(tree, "MIX", mask, layers.outputs["Image"], FOG)

    passes, image = composited(scene, layer, tmp_path, build)
    ball = passes["IndexOB"][..., 0] == 1.0
    assert_close(image, np.where(ball[..., None], np.asarray(FOG[:3]), passes["Combined"][..., :3]))
    assert 0.3 < ball.mean() < 0.8 and set(np.unique(passes["IndexOB"])) == {0.0, 1.0}


def test_the_outline_over_the_rebalanced_light_groups_in_the_compositor(addon, scene, tmp_path, mist_world):
    """The Outline pass (premultiplied) put back by Alpha Over on the image rebalanced from its light
    groups: the outlines of the hull-outlined ball (3 px) and the screen-outlined cube (2 px), kept
    unchanged while the lighting under them is changed."""
    layer = lit_scene(scene, 4)
    layer.shaderdemo.use_pass_outline = True
    for name, mode, color, width in (("Ball", "HULL", (1.0, 0.0, 1.0), 3.0),
                                     ("Back", "SCREEN", (0.0, 1.0, 0.2), 2.0)):
        outline = bpy.data.objects[name].shaderdemo.outline
        outline.enabled, outline.mode, outline.color, outline.width_mode, outline.width = \
            True, mode, color, "PIXELS", width

    def build(tree, layers):
        _, background, foreground, over = compat.compositor_alpha_over(tree)
        tree.links.new(rebalanced(tree, layers), background)
        tree.links.new(layers.outputs["Outline"], foreground)
        return over

    passes, image = composited(scene, layer, tmp_path, build)
    outline, key, fill = passes["Outline"], passes["Combined_key"][..., :3], passes["Combined_fill"][..., :3]
    alpha = outline[..., 3:4]
    assert_close(image, outline[..., :3] + (1.0 - alpha) * (2.0 * key + fill))
    assert (alpha == 1.0).sum() > 40 and ((alpha > 0.0) & (alpha < 1.0)).any() and (alpha == 0.0).mean() > 0.5
