"""A point light's shadow: six 90-degree perspective views from the light, one along each world axis,
drawn as tiles of one map, 3 columns x 2 rows. The shader picks a point's face by the dominant axis of
its offset from the light (shadow_lib.glsl: shadow_cube_lookup), so each face's view here has the axes
that lookup reads: face 2a + (s < 0) looks along s * e_a, its x along e_(a+1), its y along e_(a+2)."""

from __future__ import annotations

import math

import numpy as np

from .cascades import CascadeFit

FACES = 6
COLUMNS = 3
NO_SPLIT = 3.0e38


def face_view(position, axis: int, sign: float) -> np.ndarray:
    """World -> view of the face looking along sign * e_axis from the light at `position`."""
    basis = np.eye(3)
    view = np.eye(4)
    view[0, :3], view[1, :3], view[2, :3] = basis[(axis + 1) % 3], basis[(axis + 2) % 3], -sign * basis[axis]
    view[:3, 3] = -view[:3, :3] @ np.asarray(position, dtype=np.float64)
    return view


def depth_range(position, corners, light_range: float) -> tuple[float, float]:
    """(near, far) of the faces: far past the farthest corner (or at the light's range), near a small part
    of it (a caster may touch the light)."""
    distances = np.linalg.norm(np.asarray(corners, dtype=np.float64) - np.asarray(position, dtype=np.float64), axis=1)
    far = max(float(distances.max()) * 1.01, 1e-3) if len(distances) else 1.0
    if light_range > 0:
        far = min(far, float(light_range) * 1.01)
    return far * 1e-4, far


def point_faces(light, corners, resolution: int, perspective) -> list[CascadeFit]:
    """The six faces of `light` (a LocalLight) as cascade-like fits, `perspective(fov, near, far)` their
    projection; each texel spans 2 / resolution at unit distance (tan 45 degrees = 1)."""
    near, far = depth_range(light.position[:3], corners, light.range)
    projection = perspective(math.pi / 2, near, far)
    fits = []
    for face in range(FACES):
        axis, sign = face // 2, -1.0 if face % 2 else 1.0
        fits.append(CascadeFit(index=face, view_projection=projection @ face_view(light.position[:3], axis, sign),
                               near=near, far=far, world_size=2.0, texel_world=2.0 / resolution, start=0.0,
                               end=NO_SPLIT, blend=0.0, rect=(), projection=projection))
    return fits


def face_of(offset) -> tuple[int, np.ndarray]:
    """float64 mirror of the lookup's face choice: (face, its (u, v) in [-1, 1]) of a point at `offset` from
    the light."""
    offset = np.asarray(offset, dtype=np.float64)
    axis = int(np.argmax(np.abs(offset)))
    major = abs(offset[axis])
    return 2 * axis + int(offset[axis] < 0), np.array([offset[(axis + 1) % 3], offset[(axis + 2) % 3]]) / major
