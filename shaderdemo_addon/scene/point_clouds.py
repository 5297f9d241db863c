"""Point clouds (a Point Cloud object, or Geometry Nodes' Mesh to Points / Distribute Points output) as
drawable meshes: a small sphere (an icosahedron subdivided once, 42 corners, 80 triangles, smooth
normals) of each point's radius, with its material index. Made with numpy for all points at once."""

from __future__ import annotations

import numpy as np

from .mesh_read import MeshArrays, RawMesh, arrays_from_raw

DEFAULT_RADIUS = 0.01  # a point cloud without a radius attribute (Blender's own default)
MAX_POINTS = 200_000  # 16M triangles at most; more points are drawn up to this many, with a note


def _icosphere() -> tuple[np.ndarray, np.ndarray]:
    """(42, 3) unit vertices and (80, 3) counter-clockwise (outward) faces."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
             (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
             (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    verts = [np.array(v, dtype=np.float64) / np.linalg.norm(v) for v in verts]
    middle: dict[tuple[int, int], int] = {}

    def midpoint(a: int, b: int) -> int:
        edge = (min(a, b), max(a, b))
        if edge not in middle:
            point = verts[a] + verts[b]
            verts.append(point / np.linalg.norm(point))
            middle[edge] = len(verts) - 1
        return middle[edge]

    finer = []
    for a, b, c in faces:
        ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
        finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
    return np.array(verts, dtype=np.float32), np.array(finer, dtype=np.int32)


SPHERE_VERTS, SPHERE_FACES = _icosphere()


def _attribute(data, name: str, prop: str, width: int, dtype, count: int) -> np.ndarray | None:
    attribute = data.attributes.get(name)
    if attribute is None or attribute.domain != "POINT":
        return None
    values = np.empty(count * width, dtype)
    attribute.data.foreach_get(prop, values)
    return values.reshape(count, width) if width > 1 else values


def point_cloud_arrays(data, notes: list) -> MeshArrays:
    """Spheres of the point cloud `data` (a bpy PointCloud); `notes` gets what was not drawn."""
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
    n_verts, n_faces = len(SPHERE_VERTS), len(SPHERE_FACES)
    corners = (positions[:, None, :] + radius[:, None, None] * SPHERE_VERTS[None]).reshape(-1, 3)
    tri_corners = (np.arange(count, dtype=np.int32)[:, None, None] * n_verts + SPHERE_FACES[None]).reshape(-1, 3)
    raw = RawMesh(positions=corners.astype(np.float32), corner_verts=np.arange(count * n_verts, dtype=np.int32),
                  normals=np.tile(SPHERE_VERTS, (count, 1)), uvs=np.zeros((count * n_verts, 2), np.float32),
                  tri_faces=np.arange(count * n_faces, dtype=np.int32), tri_materials=np.repeat(materials, n_faces),
                  edges=np.zeros((0, 2), np.int32), tri_corners=tri_corners)
    return arrays_from_raw(raw)
