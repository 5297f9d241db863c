"""Positions from the scene's depth target: what glsl/lib/depth_lib.glsl's view_depth(),
view_position() and world_position() need (the DepthData block, glsl/lib/depth_data.glsl), declared
and bound from the frame context in one place, so every full-screen pass that reads the depth
reconstructs it the same way; and the float64 mirror of each function, which the tests compare the
GPU with (tests/draw/test_depth_reconstruction.py).

A full-screen pass that reads the depth declares `uniform_blocks=(depth_block(),)` in
fullscreen_shader_info, includes depth_lib.glsl and returns `bind_depth(shader, ctx)` from its bind
callback (the block must outlive the draw)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..core.glsl_source import load_glsl
from .frame_data import uniform_buffer

DEPTH_DATA_FLOATS = 10 * 4
MIN_DENOMINATOR = 1e-30  # depth_lib.glsl: view_depth's guard (behind the far plane: the far plane)
# The farthest view depth reconstructed: a projection whose far plane rounded away in float32 (clip start
# 1e-5, end 1e6: P22 = -1, the far plane at infinity) puts window depth 1 here, where a point's squared
# length is still finite in float32.
MAX_VIEW_DEPTH = 1e18


def depth_block() -> tuple[str, str, str]:
    """(typedef, struct, instance) of the DepthData block for fullscreen_shader_info's uniform_blocks
    (read per build: a live edit of depth_data.glsl rebuilds the shaders)."""
    return load_glsl("depth_data.glsl"), "DepthData", "depth_data"


class ProjectionTerms(NamedTuple):
    """What depth_lib.glsl reads of a projection, in float64 (the mirror evaluates the same formulas)."""

    row_x: np.ndarray  # row 0
    row_y: np.ndarray  # row 1
    zw: np.ndarray  # P22, P23, P32, P33
    inverse_xy: np.ndarray  # inverse of [[P00, P01], [P10, P11]]
    depth_range: tuple  # (view depth at window depth 0, at 1), lower first


def projection_terms(projection) -> ProjectionTerms:
    p = np.asarray(projection, dtype=np.float64)
    zw = np.array([p[2, 2], p[2, 3], p[3, 2], p[3, 3]])
    ends = [min(float(_solved_depth(ndc, zw)), MAX_VIEW_DEPTH) for ndc in (-1.0, 1.0)]
    return ProjectionTerms(p[0].copy(), p[1].copy(), zw, np.linalg.inv(p[:2, :2]).ravel(),
                           (min(ends), max(ends)))


def _solved_depth(ndc, zw) -> np.ndarray:
    numerator = ndc * zw[3] - zw[1]
    denominator = np.maximum(ndc * zw[2] - zw[0], MIN_DENOMINATOR)
    return numerator / denominator


def pack_depth_data(projection, view, width: int, height: int) -> bytes:
    """DepthData (depth_data.glsl) bytes for a depth target of width x height drawn with `projection`
    (view -> clip) and `view` (world -> view)."""
    terms = projection_terms(projection)
    data = np.zeros(DEPTH_DATA_FLOATS, np.float32)
    data[0:4], data[4:8], data[8:12], data[12:16] = terms.row_x, terms.row_y, terms.zw, terms.inverse_xy
    data[16:28] = np.linalg.inv(np.asarray(view, dtype=np.float64))[:3].ravel()
    data[28:32] = [width, height, 1.0 / width, 1.0 / height]
    data[32:36] = [*terms.depth_range, 0.0, 0.0]
    return data.tobytes()


def bind_depth(shader, ctx, projection=None):
    """Bind DepthData for the pass's frame context: the depth target's size, the sample's view and its
    projection (`ctx.sample.projection`, jittered in a frame of several samples: what the depth target
    was drawn with), or `projection` if given (e.g. `ctx.sample.camera_projection`, the camera's own).
    Returns the uniform buffer: the bind callback returns it so it outlives the draw."""
    sample = ctx.sample
    block = uniform_buffer(pack_depth_data(sample.projection if projection is None else projection, sample.view,
                                           ctx.width, ctx.height))
    shader.uniform_block("depth_data", block)
    return block


def view_depth_reference(window_depth, projection) -> np.ndarray:
    """float64 mirror of view_depth(): window depth [0, 1] -> distance in front of the camera."""
    terms = projection_terms(projection)
    ndc = np.asarray(window_depth, dtype=np.float64) * 2.0 - 1.0
    return np.clip(_solved_depth(ndc, terms.zw), *terms.depth_range)


def view_position_reference(pixel, window_depth, projection, size) -> np.ndarray:
    """float64 mirror of view_position(): (..., 2) pixels (framebuffer coordinates, texel centres at
    + 0.5) of a (width, height) depth target and their window depths -> (..., 3) view-space points."""
    terms = projection_terms(projection)
    z = -view_depth_reference(window_depth, projection)
    w = terms.zw[2] * z + terms.zw[3]
    ndc = np.asarray(pixel, dtype=np.float64) / np.asarray(size, dtype=np.float64) * 2.0 - 1.0
    part = ndc * w[..., None] - np.stack([terms.row_x[2], terms.row_y[2]]) * z[..., None] - \
        np.stack([terms.row_x[3], terms.row_y[3]])
    xy = part @ terms.inverse_xy.reshape(2, 2).T
    return np.concatenate([xy, z[..., None]], axis=-1)


def world_position_reference(pixel, window_depth, projection, view, size) -> np.ndarray:
    """float64 mirror of world_position(): view_position_reference taken to the world by inverse(view)."""
    points = view_position_reference(pixel, window_depth, projection, size)
    to_world = np.linalg.inv(np.asarray(view, dtype=np.float64))
    return points @ to_world[:3, :3].T + to_world[:3, 3]
