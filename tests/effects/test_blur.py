"""Gaussian blur: constant in, constant out; the impulse response is the discrete Gaussian."""

from __future__ import annotations

import itertools

import bpy
import numpy as np
import pytest
from helpers.scenes import link, material, ortho_camera, sun

from shaderdemo_addon.effects import blur

SETTINGS = list(itertools.product(("1", "2", "4"), ("5", "9", "13", "25"), (False, True)))


def use_blur(scene, downscale="2", taps="9", linear=True, sigma=3.0):
    props = scene.shaderdemo
    props.blur.enabled = True
    props.blur.downscale, props.blur.taps = downscale, taps
    props.blur.linear_sampling, props.blur.sigma = linear, sigma


def unlit_square(scene, name, x0, y0, x1, y1, color=(1.0, 1.0, 1.0, 1.0)):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x0, y0, 0), (x1, y0, 0), (x1, y1, 0), (x0, y1, 0)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material(name, color))
    ob = link(scene, name, mesh)
    ob.shaderdemo.shading_model = "UNLIT"
    return ob


@pytest.mark.parametrize("downscale, taps, linear", SETTINGS)
def test_constant_image_stays_constant(addon, scene, downscale, taps, linear):
    ortho_camera(scene)
    scene.shaderdemo.background_color = (0.3, 0.6, 0.9, 1.0)
    use_blur(scene, downscale, taps, linear, sigma=4.0)
    image = addon.render_image(scene, 50, 30)  # sizes that do not divide by 4: borders must hold
    assert np.abs(image - (0.3, 0.6, 0.9, 1.0)).max() < 1e-3


@pytest.mark.parametrize("taps, linear, tolerance", [("9", False, 1e-5), ("25", False, 1e-5),
                                                     ("9", True, 2e-3), ("25", True, 2e-3)])
def test_impulse_response_is_the_discrete_gaussian(addon, scene, taps, linear, tolerance):
    """Tolerance relative to the peak: exact taps are float32 rounding; linear sampling also
    carries the GPU's bilinear weight precision (8 fractional bits on llvmpipe)."""
    size, pixel = 33, 2.0 / 33
    ortho_camera(scene, 2.0)
    scene.shaderdemo.background_color = (0.0, 0.0, 0.0, 1.0)
    unlit_square(scene, "Impulse", -pixel / 2, -pixel / 2, pixel / 2, pixel / 2)  # exactly the centre pixel
    sigma = 1.7
    use_blur(scene, "1", taps, linear, sigma)
    image = addon.render_image(scene, size, size)[..., 0].astype(np.float64)
    weights = blur.gaussian_weights(int(taps), sigma)
    radius = len(weights) // 2
    expected = np.zeros((size, size))
    centre = size // 2
    expected[centre - radius:centre + radius + 1, centre - radius:centre + radius + 1] = np.outer(weights, weights)
    assert np.abs(image - expected).max() < tolerance * expected.max()
    assert np.abs(image - image[::-1, ::-1]).max() < tolerance * expected.max()  # symmetric
    assert np.abs(image - image.T).max() < tolerance * expected.max()
    assert image.sum() == pytest.approx(1.0, abs=1e-3)  # energy preserved


def test_weights_are_normalised_and_linear_taps_keep_the_kernel():
    for taps in blur.TAP_CHOICES:
        for sigma in (0.5, 1.0, 3.0, 40.0):
            weights = blur.gaussian_weights(taps, sigma)
            assert weights.sum() == pytest.approx(1.0, abs=1e-12) and len(weights) == taps
            exact, merged = blur.shader_taps(taps, sigma, False), blur.shader_taps(taps, sigma, True)
            assert exact[0, 1] + 2 * exact[1:, 1].sum() == pytest.approx(1.0, abs=1e-12)
            assert merged[0, 1] + 2 * merged[1:, 1].sum() == pytest.approx(1.0, abs=1e-12)
            assert len(merged) == 1 + -(-(taps // 2) // 2)  # about half the fetches
            # each merged fetch reproduces the two taps under exact bilinear interpolation
            for offset, weight in merged[1:]:
                left = int(np.floor(offset))
                frac = offset - left
                w_left = exact[left, 1] if left >= 1 else 0.0
                w_right = exact[left + 1, 1] if left + 1 < len(exact) else 0.0
                assert weight * (1 - frac) == pytest.approx(w_left, abs=1e-12)
                assert weight * frac == pytest.approx(w_right, abs=1e-12)
    assert np.array_equal(blur.gaussian_weights(9, 0.0), np.eye(9)[4])  # sigma 0: no blur


def test_blurred_frame_matches_float64_gaussian_at_full_resolution(addon, scene):
    ortho_camera(scene, 2.0)
    scene.shaderdemo.background_color = (0.0, 0.0, 0.0, 1.0)
    unlit_square(scene, "A", -0.6, -0.5, 0.1, 0.4, (1.0, 0.5, 0.2, 1.0))
    unlit_square(scene, "B", 0.2, -0.2, 0.7, 0.7, (0.1, 0.4, 1.0, 1.0))
    sharp = addon.render_image(scene, 64, 64)
    use_blur(scene, "1", "25", False, sigma=2.5)
    blurred = addon.render_image(scene, 64, 64)
    expected = blur.gaussian_blur_reference(sharp, 2.5, radius=12)
    assert np.abs(blurred - expected).max() < 1e-5


@pytest.mark.parametrize("taps", [5, 9, 13, 25])
def test_quad_taps_rebuild_the_kernel_for_both_pixels_of_a_pair(taps):
    """A pixel's own fetches (offsets k of its parity, the second pixel of a pair mirrored to -k)
    plus what its partner hands over (the partner's fetches, one texel to the side) must be the
    whole discrete Gaussian, for the first and the second pixel of a pair."""
    sigma, radius = 0.37 * taps, (taps - 1) // 2
    rows = blur.quad_taps(taps, sigma)
    expected = blur.gaussian_weights(taps, sigma)
    k = np.arange(-radius, radius + 1, 2)
    for side in (1, -1):  # this pixel's; the partner sits at +side and has side -side
        kernel = np.zeros(taps + 2)  # offsets -R-1 .. R+1 from this pixel
        np.add.at(kernel, side * k + radius + 1, rows[:, 0])
        np.add.at(kernel, side + (-side) * k + radius + 1, rows[:, 1])
        assert kernel[0] == kernel[-1] == 0.0
        assert np.abs(kernel[1:-1] - expected).max() < 1e-15


def test_quad_shared_passes_match_the_per_pixel_passes_and_float64(addon, scene):
    """The default whole-texel passes share fetches within 2x2 quads (llvmpipe's derivatives are
    per row and column, which the first blur checks). At odd sizes (pairs cut by the edge), every
    tap count: equal to the per-pixel passes and to the float64 Gaussian."""
    ortho_camera(scene, 2.0)
    scene.shaderdemo.background_color = (0.05, 0.0, 0.1, 1.0)
    unlit_square(scene, "A", -0.7, -0.45, 0.05, 0.35, (1.0, 0.5, 0.2, 1.0))
    unlit_square(scene, "B", 0.15, -0.25, 0.65, 0.75, (0.1, 0.4, 1.0, 1.0))
    width, height = 37, 23
    sharp = addon.render_image(scene, width, height)
    for taps in blur.TAP_CHOICES:
        use_blur(scene, "1", str(taps), False, sigma=taps / 5)
        shared = addon.render_image(scene, width, height)
        assert blur.quad_sharing_verified is True, "llvmpipe's dFdx/dFdy should pass the quad-sharing check"
        blur.quad_sharing_enabled = False
        try:
            per_pixel = addon.render_image(scene, width, height)
        finally:
            blur.quad_sharing_enabled = True
        expected = blur.gaussian_blur_reference(sharp, taps / 5, radius=(taps - 1) // 2)
        assert np.abs(shared - expected).max() < 1e-5, taps
        assert np.abs(shared - per_pixel).max() < 1e-5, taps


def test_quad_shared_passes_stay_exact_with_hdr_contrast(addon, scene):
    """A pixel's result passes through its partner's partial sum, so rounding is relative to the
    brightest texel of the pair's window: with a 1e4 square on a dark frame the quad-shared blur
    still matches the float64 Gaussian to float32 rounding of the peak."""
    ortho_camera(scene, 2.0)
    scene.shaderdemo.background_color = (0.01, 0.02, 0.03, 1.0)
    scene.shaderdemo.saturate = False
    hot = unlit_square(scene, "Hot", -0.2, -0.3, 0.25, 0.1)
    hot.shaderdemo.shading_model = "LIT"
    sun(scene, "Blaze", (1, 1, 1), (0, 0, 1), 1e4)
    sharp = addon.render_image(scene, 31, 21)
    assert sharp.max() > 1000.0
    use_blur(scene, "1", "9", False, sigma=1.8)
    shared = addon.render_image(scene, 31, 21)
    assert blur.quad_sharing_verified is True
    expected = blur.gaussian_blur_reference(sharp, 1.8, radius=4)
    assert np.isfinite(shared).all()
    assert np.abs(shared - expected).max() < 1e-6 * sharp.max()


def test_transparent_edges_have_no_dark_halo(addon, scene):
    ortho_camera(scene, 2.0)
    scene.render.film_transparent = True
    unlit_square(scene, "Red", -0.5, -0.5, 0.5, 0.5, (1.0, 0.2, 0.1, 1.0))
    use_blur(scene, "2", "9", True, sigma=3.0)
    image = addon.render_image(scene, 64, 64)
    alpha = image[..., 3]
    edge = (alpha > 0.05) & (alpha < 0.95)
    assert edge.sum() > 50
    straight = image[..., :3][edge] / alpha[edge][:, None]  # un-premultiplied colour at the soft edge
    assert np.abs(straight - (1.0, 0.2, 0.1)).max() < 1e-3


def test_hdr_zero_alpha_and_tiny_frames_stay_finite(addon, scene):
    ortho_camera(scene, 2.0)
    scene.render.film_transparent = True
    scene.shaderdemo.saturate = False
    hot = unlit_square(scene, "Hot", -0.3, -0.3, 0.3, 0.3, (1.0, 1.0, 1.0, 1.0))
    sun(scene, "Blaze", (1, 1, 1), (0, 0, 1), 1e4)
    hot.shaderdemo.shading_model = "LIT"
    for downscale, linear in itertools.product(("1", "2", "4"), (False, True)):
        use_blur(scene, downscale, "25", linear, sigma=6.0)
        for width, height in ((1, 1), (3, 2), (40, 40)):
            image = addon.render_image(scene, width, height)
            assert image.shape == (height, width, 4) and np.isfinite(image).all()
        assert image.max() > 1000.0 and image[0, 0, 3] < 1.0


def test_blur_off_runs_no_blur_pass_and_allocates_no_blur_texture(addon, scene):
    ortho_camera(scene)
    unlit_square(scene, "Thing", -0.5, -0.5, 0.5, 0.5)
    addon.render_image(scene, 40, 20)
    stats = addon.last_frame_stats()
    assert not [p for p in stats["passes"] if p.startswith("blur")]
    assert {t["name"] for t in stats["textures"]} == {"scene_color", "scene_depth"}
    use_blur(scene, "2", "9", True)
    addon.render_image(scene, 40, 20)
    stats = addon.last_frame_stats()
    assert stats["passes"] == ["lit_objects", "blur_downscale", "blur_horizontal", "blur_vertical",
                               "blur_upscale_composite"]
    sizes = {t["name"]: t["size"] for t in stats["textures"]}
    assert sizes == {"scene_color": [40, 20], "scene_depth": [40, 20], "blur_down": [20, 10], "blur_h": [20, 10],
                     "blur_v": [20, 10], "blur_output": [40, 20]}
    scene.shaderdemo.blur.downscale = "1"
    addon.render_image(scene, 40, 20)
    assert "blur_downscale" not in addon.last_frame_stats()["passes"]


def test_widgets_are_drawn_after_the_blur_unblurred(addon, scene):
    ortho_camera(scene, 4.0)
    unlit_square(scene, "Floor", -2, -2, 2, 2, (0.2, 0.2, 0.2, 1.0))
    light = sun(scene, "Key", (1.0, 0.0, 0.0), (1.0, 0.0, 0.3), 1.0)
    light.location = (0.0, 0.0, 1.0)
    scene.shaderdemo.widgets.in_render = True
    use_blur(scene, "2", "9", True, sigma=4.0)
    image = addon.render_image(scene, 64, 64)
    assert addon.last_frame_stats()["passes"][-1] == "light_widgets"
    red = (image[..., 0] > 0.9) & (image[..., 1] < 0.3)
    assert red.sum() > 5  # the arrow is crisp, full colour, on the blurred frame


def _box_reference(image: np.ndarray, factor: int) -> np.ndarray:
    """float64 mean of each factor x factor block, the last row and column repeated where a block overhangs."""
    height, width = image.shape[:2]
    out_h, out_w = round(height / factor), round(width / factor)
    rows = np.minimum(np.arange(out_h)[:, None] * factor + np.arange(factor)[None], height - 1)
    cols = np.minimum(np.arange(out_w)[:, None] * factor + np.arange(factor)[None], width - 1)
    blocks = image.astype(np.float64)[rows[:, :, None, None], cols[None, None, :, :]]  # (oh, f, ow, f, 4)
    return blocks.mean(axis=(1, 3))


@pytest.mark.parametrize("factor", [2, 4])
@pytest.mark.parametrize("size", [(48, 32), (37, 21)])
def test_downscale_pass_is_the_box_filter(addon, factor, size):
    """The downscale shader's bilinear fetches at 2x2-block corners against a float64 box filter,
    on random HDR data, at sizes that do and do not divide. Tolerance: float32 rounding of the
    GPU's filter (measured 1.3e-6 of the largest value); a wrong block or weight is O(1)."""
    import gpu

    from shaderdemo_addon.draw.frame_graph import _sync

    width, height = size
    rng = np.random.default_rng(factor * 100 + width)
    image = (rng.random((height, width, 4)) * np.array([1.0, 10.0, 1000.0, 1.0])).astype(np.float32)
    source = gpu.types.GPUTexture((width, height), format="RGBA32F",
                                  data=gpu.types.Buffer("FLOAT", image.size, image.ravel().tolist()))
    out_w, out_h = max(1, round(width / factor)), max(1, round(height / factor))
    target = gpu.types.GPUTexture((out_w, out_h), format="RGBA32F")
    renderer = addon.render.renderer.get_renderer()
    shader = renderer.shaders.get(f"blur_downscale_{factor}")
    framebuffer = gpu.types.GPUFrameBuffer(color_slots=(target,))
    with framebuffer.bind():
        gpu.state.viewport_set(0, 0, out_w, out_h)
        shader.bind()
        shader.uniform_sampler("source", source)
        renderer.fullscreen_batch().draw(shader)
    _sync(target)
    result = np.array(target.read().to_list(), np.float32).reshape(out_h, out_w, 4)
    expected = _box_reference(image, factor)
    assert np.abs(result - expected).max() <= 1e-5 * np.abs(expected).max()


def test_strength_mixes_the_sharp_and_the_blurred_frame(addon, scene):
    ortho_camera(scene, 2.0)
    scene.shaderdemo.background_color = (0.0, 0.0, 0.0, 1.0)
    unlit_square(scene, "A", -0.6, -0.5, 0.1, 0.4, (1.0, 0.5, 0.2, 1.0))
    sharp = addon.render_image(scene, 48, 48)
    use_blur(scene, "2", "9", False, sigma=3.0)
    full = addon.render_image(scene, 48, 48)
    scene.shaderdemo.blur.strength = 0.25
    quarter = addon.render_image(scene, 48, 48)
    assert np.abs(full - sharp).max() > 0.1
    assert np.abs(quarter - (0.75 * sharp + 0.25 * full)).max() < 1e-5
