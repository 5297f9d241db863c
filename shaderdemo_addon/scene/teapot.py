"""The Utah teapot as a Blender mesh: Newell's 32 Bezier patches (data/utah_teapot.json), evaluated
on the CPU at a chosen resolution with the tessellation module's patch code, welded along the
patch seams, with the patches' analytic normals and per-patch UVs."""

from __future__ import annotations

import json
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from .welding import coincident_groups
from .tessellation import bicubic_patches, unit_vectors

DATA = Path(__file__).resolve().parent / "data" / "utah_teapot.json"
DATA_HEIGHT = 3.15  # the data's z extent (bottom at 0, lid knob at 3.15)
WELD_STEP = 1e-6  # of the height: patch seams evaluate equal to ~1e-15, so such points are one vertex
POLE_NUDGE = 1e-3  # where a patch row collapses to a point, take the normal this far inside
MAX_RESOLUTION = 64
# Welded separately: the handle's lower end names one of the body's control points (68), and a
# vertex shared there would average the body's and the handle's normals.
PARTS = np.array([0] * 12 + [1] * 4 + [2] * 4 + [3] * 8 + [0] * 4)  # pot (rim, body, bottom), handle, spout, lid


@lru_cache(maxsize=1)
def control_points() -> np.ndarray:
    """(32, 4, 4, 3) control points, float64, z up."""
    data = json.loads(DATA.read_text())
    points = np.asarray(data["points"], np.float64)
    return points[np.asarray(data["patches"], np.int64)].reshape(32, 4, 4, 3)


@dataclass
class TeapotGeometry:
    positions: np.ndarray  # (V, 3) welded vertices
    normals: np.ndarray  # (V, 3) unit, outward
    loop_vertices: np.ndarray  # (L,) vertex index of each face corner
    loop_starts: np.ndarray  # (F,) first corner of each face (quads; triangles at the poles)
    loop_uvs: np.ndarray  # (L, 2) each patch's (v, u) parameters

    @property
    def face_sizes(self) -> np.ndarray:
        return np.diff(np.append(self.loop_starts, len(self.loop_vertices)))


def teapot_geometry(resolution: int = 8, height: float = 2.0) -> TeapotGeometry:
    """Patches evaluated on (resolution + 1)^2 grids, bottom centre at the origin, `height` tall."""
    if not 1 <= int(resolution) <= MAX_RESOLUTION:
        raise ValueError(f"teapot resolution must be 1..{MAX_RESOLUTION}, got {resolution}")
    if not np.isfinite(height) or height <= 0.0:
        raise ValueError(f"teapot height must be positive, got {height}")
    n = int(resolution)
    control = control_points() * (height / DATA_HEIGHT)
    params = np.linspace(0.0, 1.0, n + 1)
    positions, along_u, along_v = bicubic_patches(control, params)
    normals = np.cross(along_v, along_u)  # the data's du x dv faces inward
    # rows that collapse to a point (lid knob, bottom centre) have no cross product there
    nudged = bicubic_patches(control, np.clip(params, POLE_NUDGE, 1.0 - POLE_NUDGE))
    length = np.linalg.norm(normals, axis=-1, keepdims=True)
    normals = np.where(length > 1e-9 * height * height, normals, np.cross(nudged[2], nudged[1]))

    grid_points = positions.reshape(-1, 3)
    first, welded = coincident_groups(grid_points, height * WELD_STEP, labels=np.repeat(PARTS, (n + 1) ** 2))
    vertex_normals = np.zeros((len(first), 3))
    np.add.at(vertex_normals, welded, unit_vectors(normals.reshape(-1, 3)))

    # one quad per grid cell, corners (u, v), (u, v+1), (u+1, v+1), (u+1, v): counter-clockwise from outside
    grid = np.arange(32 * (n + 1) ** 2).reshape(32, n + 1, n + 1)
    cells = np.stack([grid[:, :-1, :-1], grid[:, :-1, 1:], grid[:, 1:, 1:], grid[:, 1:, :-1]], axis=-1).reshape(-1, 4)
    quads = welded[cells]
    keep = quads != np.roll(quads, -1, axis=1)  # a corner equal to the next is a collapsed edge
    faces = keep.sum(axis=1) >= 3
    keep &= faces[:, None]
    uv_grid = np.stack(np.meshgrid(params, params, indexing="ij"), axis=-1)[..., ::-1]  # (u, v) -> (v, u)
    cell_uvs = np.broadcast_to(uv_grid, (32, n + 1, n + 1, 2)).reshape(-1, 2)[cells]
    sizes = keep.sum(axis=1)[faces]
    return TeapotGeometry(
        positions=grid_points[first],
        normals=unit_vectors(vertex_normals),
        loop_vertices=quads[keep],
        loop_starts=np.concatenate([[0], np.cumsum(sizes)[:-1]]),
        loop_uvs=cell_uvs[keep],
    )


def teapot_mesh(name: str = "Teapot", resolution: int = 8, height: float = 2.0):
    """A new smooth-shaded bpy mesh of the teapot (custom normals = the patches' normals)."""
    import bpy

    geometry = teapot_geometry(resolution, height)
    mesh = bpy.data.meshes.new(name)
    mesh.vertices.add(len(geometry.positions))
    mesh.vertices.foreach_set("co", geometry.positions.astype(np.float32).ravel())
    mesh.loops.add(len(geometry.loop_vertices))
    mesh.loops.foreach_set("vertex_index", geometry.loop_vertices.astype(np.int32))
    mesh.polygons.add(len(geometry.loop_starts))
    mesh.polygons.foreach_set("loop_start", geometry.loop_starts.astype(np.int32))
    uv_layer = mesh.uv_layers.new(name="UVMap")
    uv_layer.data.foreach_set("uv", geometry.loop_uvs.astype(np.float32).ravel())
    mesh.update(calc_edges=True)
    mesh.shade_smooth()
    mesh.normals_split_custom_set_from_vertices(geometry.normals.astype(np.float32))
    return mesh


__all__ = ["TeapotGeometry", "teapot_geometry", "teapot_mesh", "control_points"]
