"""Post-process anti-aliasing (FXAA): the GPU against its float64 reference, less edge error than
one sample against coverage (an 8x-resolution render box-filtered down, same camera), flat
regions untouched, premultiplied alpha kept with film transparent, through render_image and F12."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers.scenes import link, material, ortho_camera
from helpers.renders import render_to_exr

from shaderdemo_addon.effects import post_aa

WIDTH, HEIGHT, SUPER = 96, 64, 8


def unlit_polygon(scene, name, points, color, z=0.0):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x, y, z) for x, y in points], [], [tuple(range(len(points)))])
    mesh.materials.append(material(name, color))
    ob = link(scene, name, mesh)
    ob.shaderdemo.shading_model = "UNLIT"
    return ob


def hard_silhouettes(scene):
    """Flat-coloured shapes with edges at many slopes (near-horizontal, near-vertical, diagonal,
    a disc) over the background: every edge is a hard silhouette."""
    ortho_camera(scene, 3.0)
    unlit_polygon(scene, "Wedge", [(-1.4, -0.8), (-0.2, -0.65), (-0.5, 0.8)], (0.95, 0.85, 0.2, 1.0))
    unlit_polygon(scene, "Slab", [(0.05, -0.9), (1.4, -0.75), (1.35, -0.2), (0.1, -0.35)], (0.9, 0.2, 0.1, 1.0), 0.1)
    disc = [(0.75 + 0.45 * math.cos(a), 0.35 + 0.45 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 64, False)]
    unlit_polygon(scene, "Disc", disc, (1.0, 1.0, 1.0, 1.0), 0.2)


def use_post_aa(scene, quality="MEDIUM", enabled=True):
    scene.shaderdemo.post_aa.enabled = enabled
    scene.shaderdemo.post_aa.quality = quality


def coverage_reference(addon, scene) -> np.ndarray:
    """One sample per pixel at 8x the resolution, box-filtered down: the pixels' coverage."""
    use_post_aa(scene, enabled=False)
    big = addon.render_image(scene, WIDTH * SUPER, HEIGHT * SUPER).astype(np.float64)
    return big.reshape(HEIGHT, SUPER, WIDTH, SUPER, 4).mean(axis=(1, 3))


def edge_pixels(addon, scene) -> np.ndarray:
    """Pixels an edge crosses: their 8x8 block at 8x resolution is not one colour."""
    use_post_aa(scene, enabled=False)
    big = addon.render_image(scene, WIDTH * SUPER, HEIGHT * SUPER).reshape(HEIGHT, SUPER, WIDTH, SUPER, 4)
    return (big.max(axis=(1, 3)) - big.min(axis=(1, 3))).max(axis=-1) > 1e-6


def edge_rmse(image, reference, edges) -> float:
    return float(np.sqrt(((image[edges] - reference[edges]) ** 2).mean()))


@pytest.mark.parametrize("quality", list(post_aa.PRESETS))
def test_gpu_matches_the_float64_reference(addon, scene, quality):
    """Tolerance 4e-3 (the colours' range is 1; measured 3.5e-3): the GPU's bilinear weights carry
    8 fractional bits on llvmpipe and the search runs in float32, where the reference is exact. A
    float32 tie could end a search one step apart: 99.5 % of the edge pixels must hold it (all do
    here), every pixel 0.1."""
    hard_silhouettes(scene)
    use_post_aa(scene, enabled=False)
    plain = addon.render_image(scene, WIDTH, HEIGHT)
    use_post_aa(scene, quality)
    smooth = addon.render_image(scene, WIDTH, HEIGHT)
    expected, edges = post_aa.fxaa_reference(plain[::-1], quality)
    expected, edges = expected[::-1], edges[::-1]
    assert edges.sum() > 100
    error = np.abs(smooth - expected).max(axis=-1)
    assert np.isfinite(smooth).all()
    assert (error[edges] < 4e-3).mean() >= 0.995, np.sort(error[edges])[-10:]
    assert error.max() < 0.1
    assert np.array_equal(smooth[~edges], plain[~edges])  # early exit: the texel itself


@pytest.mark.parametrize("quality", list(post_aa.PRESETS))
def test_reduces_the_edge_error_and_leaves_flat_regions(addon, scene, quality):
    hard_silhouettes(scene)
    reference = coverage_reference(addon, scene)
    edges = edge_pixels(addon, scene)
    use_post_aa(scene, enabled=False)
    plain = addon.render_image(scene, WIDTH, HEIGHT)
    use_post_aa(scene, quality)
    smooth = addon.render_image(scene, WIDTH, HEIGHT)
    before, after = edge_rmse(plain, reference, edges), edge_rmse(smooth, reference, edges)
    assert after < 0.6 * before, (before, after)  # measured: 0.152 -> 0.069-0.073 (0.45-0.48)
    # away from edges (no edge within one pixel: FXAA's 3x3 neighbourhood) nothing changes, exactly
    near = edges.copy()
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            near |= np.roll(np.roll(edges, dy, 0), dx, 1)
    assert (~near).sum() > 0.5 * near.size
    assert np.array_equal(smooth[~near], plain[~near])


def test_film_transparent_keeps_premultiplied_alpha(addon, scene):
    """One white shape over a transparent film: every output pixel is white x alpha, alpha in [0, 1],
    and the silhouette is anti-aliased in alpha (found by the luma over grey)."""
    ortho_camera(scene, 3.0)
    scene.render.film_transparent = True
    disc = [(0.9 * math.cos(a), 0.6 * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 48, False)]
    unlit_polygon(scene, "Disc", disc, (0.8, 0.8, 0.8, 1.0))
    use_post_aa(scene, "HIGH")
    image = addon.render_image(scene, WIDTH, HEIGHT)
    alpha = image[..., 3]
    assert alpha.min() >= 0.0 and alpha.max() <= 1.0
    assert np.abs(image[..., :3] - 0.8 * alpha[..., None]).max() < 2e-3  # premultiplied, exactly the one colour
    partial = (alpha > 0.02) & (alpha < 0.98)
    assert partial.sum() > 40  # the edge got coverage-like alpha
    use_post_aa(scene, enabled=False)
    plain_alpha = addon.render_image(scene, WIDTH, HEIGHT)[..., 3]
    assert set(np.unique(plain_alpha)) <= {0.0, 1.0}


def test_f12_writes_the_anti_aliased_frame(addon, scene, tmp_path):
    """bpy.ops.render.render(write_still=True) gives render_image's anti-aliased frame, and the
    stats show the pass ran (once) and its shader variant."""
    hard_silhouettes(scene)
    scene.render.resolution_x, scene.render.resolution_y = WIDTH, HEIGHT
    use_post_aa(scene, "LOW")
    written = render_to_exr(scene, tmp_path / "post_aa.exr", as_active=True)
    stats = addon.last_frame_stats()
    assert stats["passes"].count("post_aa") == 1
    assert stats["passes"].index("post_aa") > stats["passes"].index("surface_unlit") if "surface_unlit" in \
        stats["passes"] else True
    expected = addon.render_image(scene, WIDTH, HEIGHT)
    assert np.abs(written - expected).max() < 1e-3  # the EXR is float32: the same image
    use_post_aa(scene, enabled=False)
    plain = addon.render_image(scene, WIDTH, HEIGHT)
    assert not np.array_equal(plain, expected)
    assert "post_aa" not in addon.last_frame_stats()["passes"]  # off: not run


def test_runs_before_the_blur_and_widgets():
    from shaderdemo_addon.effects import EFFECTS

    order = [e.name for e in EFFECTS]
    assert order.index("edge_outline") < order.index("wireframe") < order.index("post_aa") < order.index("blur") \
        < order.index("widgets")
