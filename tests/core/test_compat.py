"""shaderdemo_addon.core.compat: each version-dependent choice works on the Blender running the suite."""

from __future__ import annotations

import bpy
import numpy as np

from shaderdemo_addon.core import compat


def test_version_is_blenders():
    assert compat.VERSION == tuple(bpy.app.version) and compat.VERSION >= (4, 2, 0)


def test_eevee_engine_id_is_accepted(scene):
    scene.render.engine = compat.EEVEE_ENGINE
    assert scene.render.engine == compat.EEVEE_ENGINE
    scene.render.engine = "SHADERDEMO"


def test_compositor_gaussian_blur_of_an_impulse_then_restore(scene):
    """The compositor set-up the benchmarks and the accuracy report use: a one-pixel impulse comes
    out as a symmetric, normalised bell of the asked size, and restore() leaves the scene as it was."""
    size, n = 6, 33
    scene.render.engine = "BLENDER_WORKBENCH"
    scene.render.resolution_x = scene.render.resolution_y = n
    scene.render.use_compositing = True
    scene.render.compositor_device = "CPU"
    image = bpy.data.images.new("impulse", n, n, float_buffer=True, alpha=True)
    pixels = np.zeros((n, n, 4), np.float32)
    pixels[n // 2, n // 2] = 1.0
    image.pixels.foreach_set(pixels.ravel())
    before = (scene.compositing_node_group,) if compat.VERSION >= (5, 0, 0) else (scene.use_nodes,)
    tree, output, restore = compat.compositor_tree(scene, "impulse_blur")
    try:
        source = tree.nodes.new("CompositorNodeImage")
        source.image = image
        blur = tree.nodes.new("CompositorNodeBlur")
        compat.set_gaussian_blur(blur, size)
        tree.links.new(source.outputs[0], blur.inputs[0])
        tree.links.new(blur.outputs[0], output)
        bpy.ops.render.render(scene=scene.name)
        result = bpy.data.images["Render Result"]
        path = bpy.app.tempdir + "impulse.exr"
        scene.render.image_settings.file_format, scene.render.image_settings.color_depth = "OPEN_EXR", "32"
        result.save_render(path, scene=scene)
        out = bpy.data.images.load(path)
        blurred = np.empty(n * n * 4, np.float32)
        out.pixels.foreach_get(blurred)
        bpy.data.images.remove(out)
    finally:
        restore()
        bpy.data.images.remove(image)
        scene.render.engine = "SHADERDEMO"
    red = blurred.reshape(n, n, 4)[..., 0]
    c = n // 2
    assert abs(red.sum() - 1.0) < 1e-3  # normalised
    assert 0.0 < red[c, c] < 0.2 and red[c, c] == red.max()  # spread out, peak at the impulse
    assert np.allclose(red, red.T, atol=1e-6) and np.allclose(red, red[::-1, ::-1], atol=1e-6)  # symmetric
    assert red[c, c + size] > 0.0 and np.all(red[:, : c - size - 1] < 1e-6)  # reaches `size` pixels, no further
    after = (scene.compositing_node_group,) if compat.VERSION >= (5, 0, 0) else (scene.use_nodes,)
    assert after == before
