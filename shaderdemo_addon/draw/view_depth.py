"""The uniforms of glsl/lib/depth_lib.glsl's view_depth(), declared and bound in one place, so every
full-screen pass that reads the scene's depth reconstructs it the same way."""

from __future__ import annotations

import numpy as np

PUSH_CONSTANTS = (("VEC4", "inverse_projection_z"), ("VEC4", "inverse_projection_w"))


def bind_view_depth(shader, projection: np.ndarray) -> None:
    """Rows 2 and 3 of inverse(projection): what view_depth() needs of the camera."""
    inverse = np.linalg.inv(np.asarray(projection, dtype=np.float64))
    shader.uniform_float("inverse_projection_z", inverse[2].tolist())
    shader.uniform_float("inverse_projection_w", inverse[3].tolist())


def view_depth_reference(window_depth, projection: np.ndarray) -> np.ndarray:
    """float64 mirror of view_depth(): window depth [0, 1] -> distance in front of the camera."""
    inverse = np.linalg.inv(np.asarray(projection, dtype=np.float64))
    ndc = np.asarray(window_depth, dtype=np.float64) * 2.0 - 1.0
    z = inverse[2, 2] * ndc + inverse[2, 3]
    w = inverse[3, 2] * ndc + inverse[3, 3]
    return np.where(np.abs(w) > 1e-30, -z / np.where(np.abs(w) > 1e-30, w, 1.0), 0.0)
