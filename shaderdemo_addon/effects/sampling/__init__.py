"""Samples per pixel: where each of a frame's samples looks (a sub-pixel jitter of the camera) and how
the samples are summed. render/sampling.py runs the loop; this module holds the numbers and the shader.

The jitter of sample k is point k + 1 of the Halton (2, 3) sequence (point 0 is (0, 0), which the
filter's inverse CDF would send to its very corner; measured on tests/test_sampling.py's scene, the
8-sample edge error is 0.32 of one sample's this way, 0.36 with the pixel centre as the first
point). One sample is not jittered at all (render/sampling.py runs it as a frame always ran). Each
point is mapped through the inverse CDF of Blender's film filter: Blackman-Harris of
radius `scene.render.filter_size` pixels, separable, as Cycles' filter table and EEVEE's film use it
(EEVEE: weight of the distance d is BH(0.5 + d / (2 filter_size))). The samples are distributed as
the filter weighs them (importance sampling), so each carries the same weight: the accumulated sum
divided by the count is the filtered pixel, and a viewport that stops at any count shows a valid image.

GLSL: sample_scale_frag.glsl (accumulate, normalise, composite).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...draw.fullscreen import fullscreen_shader_info

GOLDEN = 0.6180339887  # a dither's turn per sample: any N consecutive samples spread their thresholds evenly


def sample_turn(index: int) -> float:
    """Sample `index`'s turn in [0, 1): what per-pixel dithers (a Dithered material's shadow, a cascade
    band's choice) add to their threshold, so that their samples average to what they dither."""
    return (index * GOLDEN) % 1.0


# render/sparse_samples.py's rule: a second difference of depth beyond this fraction of the first
# differences is a coverage edge or crease; of colour beyond this (any channel, linear) a shading edge
SPARSE_DEPTH_RELATIVE, SPARSE_DEPTH_FLOOR, SPARSE_COLOR_CURVATURE = 0.25, 1e-6, 0.01
_SPARSE_DEFINES = (("SPARSE_DEPTH_RELATIVE", repr(SPARSE_DEPTH_RELATIVE)), ("SPARSE_DEPTH_FLOOR", repr(SPARSE_DEPTH_FLOOR)),
                   ("SPARSE_COLOR_CURVATURE", repr(SPARSE_COLOR_CURVATURE)))
SHADERS = {
    "sample_scale": lambda: fullscreen_shader_info("sample_scale_frag.glsl", ("source",), (("FLOAT", "scale"),)),
    "sample_changes": lambda: fullscreen_shader_info("sample_changes_frag.glsl", ("depth", "color"),
                                                     defines=_SPARSE_DEFINES),
    "sample_dilate": lambda: fullscreen_shader_info("sample_dilate_frag.glsl", ("source",), (("INT", "reach"),)),
    "sample_reuse": lambda: fullscreen_shader_info("sample_reuse_frag.glsl", ("first", "changes"),
                                                   (("VEC2", "shift"),), defines=("FULLSCREEN_AT_NEAR_PLANE",)),
    "sample_depth": lambda: fullscreen_shader_info("sample_depth_frag.glsl", ("first_depth", "changes"),
                                                   (("VEC2", "shift"),)),
}
BH = (0.35875, -0.48829, 0.14128, -0.01168)  # Blackman-Harris: sum of a_n cos(2 pi n s), s in [0, 1]
_CDF_POINTS = 4097


@dataclass(frozen=True)
class SamplingValues:
    """snapshot.values.sampling: the sample counts, checked at the boundary (1..1024)."""

    render_samples: int
    viewport_samples: int


def frame_values(record) -> SamplingValues:
    return SamplingValues(int(record.render_samples), int(record.viewport_samples))


def radical_inverse(index: np.ndarray, base: int) -> np.ndarray:
    """The van der Corput radical inverse of each index in `base` (float64, in [0, 1))."""
    index = np.asarray(index, dtype=np.int64).copy()
    result = np.zeros(index.shape, dtype=np.float64)
    scale = 1.0 / base
    while np.any(index > 0):
        result += (index % base) * scale
        index //= base
        scale /= base
    return result


def blackman_harris(s: np.ndarray) -> np.ndarray:
    """The Blackman-Harris window at s in [0, 1] (s = 0.5: the centre, weight 1)."""
    t = 2.0 * math.pi * np.asarray(s, dtype=np.float64)
    return sum(a * np.cos(n * t) for n, a in enumerate(BH))


def _bh_cdf(s: np.ndarray) -> np.ndarray:
    """The normalised integral of blackman_harris from 0 to s."""
    t = 2.0 * math.pi * s
    integral = BH[0] * s + sum(a * np.sin(n * t) / (2.0 * math.pi * n) for n, a in enumerate(BH) if n)
    return integral / BH[0]


_S = np.linspace(0.0, 1.0, _CDF_POINTS)
_CDF = _bh_cdf(_S)


def filter_offset(u: np.ndarray, filter_size: float) -> np.ndarray:
    """Offsets in pixels distributed as the Blackman-Harris filter of radius `filter_size` (u uniform
    in [0, 1); u = 0.5 -> 0)."""
    s = np.interp(np.asarray(u, dtype=np.float64), _CDF, _S)
    return (s - 0.5) * 2.0 * max(float(filter_size), 0.0)


def sample_offsets(first: int, count: int, filter_size: float) -> np.ndarray:
    """(count, 2) sub-pixel offsets in pixels of samples first .. first + count - 1 of a frame of several."""
    index = np.arange(first + 1, first + count + 1)
    u = np.stack([radical_inverse(index, 2), radical_inverse(index, 3)], axis=1)
    return filter_offset(u, filter_size)


def jittered(view_projection: np.ndarray, offset, width: int, height: int) -> np.ndarray:
    """`view_projection` with the image moved by `offset` pixels (x right, y up): clip x, y shifted by
    2 offset / size times w, so perspective and orthographic cameras move alike."""
    matrix = np.array(view_projection, dtype=np.float64)
    matrix[0] += (2.0 * float(offset[0]) / width) * matrix[3]
    matrix[1] += (2.0 * float(offset[1]) / height) * matrix[3]
    return matrix
