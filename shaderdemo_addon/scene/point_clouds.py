"""Point clouds (a Point Cloud object, or Geometry Nodes' Mesh to Points / Distribute Points output) as
drawable meshes, in the shape Blender's own rasterisers draw them (Workbench and EEVEE: the draw
module's `pointcloud_get_pos_nor_radius` and its `half_octahedron_tris`): each point a half octahedron
facing the camera, a tip towards the eye and four corners at `radius` along the camera's sideways
axes, so its silhouette is a square of diagonal 2 x radius (area 2 r^2, 0.64 of the disc's), normals
from the centre to each corner. Made with numpy for all points at once, for the frame's camera.

Blender takes a point's world radius as radius x the mean of |the model matrix's row sums| (its
`dot(abs(mat3(ModelMatrix) * r.www), 1/3)`), and so does this."""

from __future__ import annotations

import numpy as np

from .mesh_read import MeshArrays, RawMesh, arrays_from_raw

DEFAULT_RADIUS = 0.01  # a point cloud without a radius attribute (Blender's own default)
MAX_POINTS = 200_000  # 800k triangles at most; more points are drawn up to this many, with a note
# The shape of one point: corner 0 the tip (towards the eye), 1-4 the square's corners; counter-
# clockwise seen from the eye (Blender's half_octahedron_tris).
SHAPE_TRIANGLES = np.array([(0, 1, 2), (0, 2, 3), (0, 3, 4), (0, 4, 1)], dtype=np.int32)
CORNERS = 5


def _attribute(data, name: str, prop: str, width: int, dtype, count: int) -> np.ndarray | None:
    attribute = data.attributes.get(name)
    if attribute is None or attribute.domain != "POINT":
        return None
    values = np.empty(count * width, dtype)
    attribute.data.foreach_get(prop, values)
    return values.reshape(count, width) if width > 1 else values


def _unit(vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Rows of `vectors` normalised; `fallback` (a unit row) where a row has no length."""
    length = np.linalg.norm(vectors, axis=1, keepdims=True)
    return np.where(length > 1e-12, vectors / np.maximum(length, 1e-30), fallback)


def facing_shapes(centres: np.ndarray, radii: np.ndarray, eye: np.ndarray | None, view_to_world: np.ndarray):
    """(points, 5, 3) world corners and unit normals of each point's shape (float64), facing `eye`
    (a world position; None: an orthographic camera, every point facing the view's +Z)."""
    towards_eye = view_to_world[:3, 2] / max(np.linalg.norm(view_to_world[:3, 2]), 1e-30)
    sideways = view_to_world[:3, 0] / max(np.linalg.norm(view_to_world[:3, 0]), 1e-30)
    up = view_to_world[:3, 1] / max(np.linalg.norm(view_to_world[:3, 1]), 1e-30)
    z = np.broadcast_to(towards_eye, centres.shape) if eye is None else _unit(eye - centres, towards_eye)
    y = _unit(np.cross(sideways, z), up)
    x = np.cross(y, z)
    normals = np.stack([z, x, y, -x, -y], axis=1)
    return centres[:, None, :] + radii[:, None, None] * normals, normals


def point_cloud_arrays(data, notes: list, model: np.ndarray | None = None, eye: np.ndarray | None = None,
                       view_to_world: np.ndarray | None = None) -> MeshArrays:
    """The shapes of the point cloud `data` (a bpy PointCloud) drawn with object matrix `model`, facing
    the camera (`eye`: its world position, None when orthographic; `view_to_world`: its world matrix);
    `notes` gets what was not drawn."""
    model = np.eye(4) if model is None else np.asarray(model, dtype=np.float64)
    view_to_world = np.eye(4) if view_to_world is None else np.asarray(view_to_world, dtype=np.float64)
    count = len(data.points)
    if count > MAX_POINTS:
        notes.append(f"{count} points: only the first {MAX_POINTS} are drawn")
    positions = _attribute(data, "position", "vector", 3, np.float32, count)
    radius = _attribute(data, "radius", "value", 1, np.float32, count)
    materials = _attribute(data, "material_index", "value", 1, np.int32, count)
    count = min(count, MAX_POINTS)
    positions = np.zeros((0, 3), np.float32) if positions is None else positions[:count]
    radius = np.full(count, DEFAULT_RADIUS, np.float32) if radius is None else radius[:count]
    materials = np.zeros(count, np.int32) if materials is None else np.clip(materials[:count], 0, 32767)
    bad = ~(np.isfinite(radius) & (radius >= 0.0))
    if bad.any():
        notes.append(f"{int(bad.sum())} points with a negative or non-finite radius drawn with radius 0")
        radius = np.where(bad, 0.0, radius).astype(np.float32)
    linear = model[:3, :3]
    determinant = np.linalg.det(linear) if np.isfinite(linear).all() else 0.0
    if count and not abs(determinant) > 1e-30:
        count = 0  # a flat or non-finite transform: nothing to see (the snapshot names a non-finite one)
    positions, radius, materials = positions[:count], radius[:count], materials[:count]
    centres = positions.astype(np.float64) @ linear.T + model[:3, 3]
    world_radius = radius.astype(np.float64) * float(np.abs(linear.sum(axis=1)).mean())
    corners, normals = facing_shapes(centres, world_radius, eye, view_to_world)
    if count:  # back into object space: the draw applies the model matrix (and its cofactor to normals)
        corners = (corners.reshape(-1, 3) - model[:3, 3]) @ np.linalg.inv(linear).T
        normals = _unit(normals.reshape(-1, 3) @ linear, np.array([0.0, 0.0, 1.0]))
    # A mirrored matrix reverses the winding: made in world space, the shape is wound as a mesh of a
    # mirrored object is (seen from its back), which the cofactor normals and the two-sided flip expect.
    shape = SHAPE_TRIANGLES[:, ::-1] if determinant < 0.0 else SHAPE_TRIANGLES
    tri_corners = (np.arange(count, dtype=np.int32)[:, None, None] * CORNERS + shape[None]).reshape(-1, 3)
    n_corners = count * CORNERS
    raw = RawMesh(positions=np.asarray(corners, np.float64).reshape(-1, 3).astype(np.float32),
                  corner_verts=np.arange(n_corners, dtype=np.int32),
                  normals=np.asarray(normals, np.float64).reshape(-1, 3).astype(np.float32),
                  uvs=np.zeros((n_corners, 2), np.float32),
                  tri_faces=np.arange(count * len(SHAPE_TRIANGLES), dtype=np.int32),
                  tri_materials=np.repeat(materials, len(SHAPE_TRIANGLES)),
                  edges=np.zeros((0, 2), np.int32), tri_corners=tri_corners)
    return arrays_from_raw(raw)
