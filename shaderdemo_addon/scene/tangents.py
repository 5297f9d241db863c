"""Per-corner tangents of a mesh for tangent-space normal maps: Blender's own MikkTSpace
(`Mesh.calc_tangents`, what EEVEE and the bakers use) where it computes them (triangles and quads),
else the same construction in numpy over the loop triangles (meshes with n-gons, which
calc_tangents refuses). Read only for the meshes a tangent-space Normal Map needs, once per cached
mesh and UV map (kept on its MeshArrays)."""

from __future__ import annotations

import numpy as np

from .mesh_read import read_mesh

NO_TANGENT = (0.0, 0.0, 0.0, 1.0)  # what EEVEE's shader reads without tangents: the mesh normal is kept


def read_tangents(arrays, object_eval, uv_maps) -> list[str]:
    """Give `arrays` (a cached mesh's MeshArrays) the tangents of each of `uv_maps` ('' its active render
    UV map) it does not have yet, read from the evaluated object's mesh; the UV maps it cannot have."""
    missing = [uv for uv in uv_maps if uv not in arrays.corner_tangents]
    if missing:
        mesh = object_eval.to_mesh()
        try:
            for uv in missing:
                tangents = None if mesh is None else mesh_tangents(mesh, uv or arrays.uv_map)
                ok = tangents is not None and len(tangents) == arrays.corner_count
                arrays.corner_tangents[uv] = tangents if ok else None
        finally:
            object_eval.to_mesh_clear()
    return [uv for uv in uv_maps if arrays.corner_tangents.get(uv) is None]


def mesh_tangents(mesh, uv_name: str) -> np.ndarray | None:
    """(corners, 4) float32 unit tangents and the bitangent's sign, from the UV map `uv_name`; None when
    the mesh has no such UV map."""
    if uv_name not in mesh.uv_layers:
        return None
    corners = len(mesh.loops)
    if corners == 0:
        return np.zeros((0, 4), np.float32)
    sizes = np.empty(len(mesh.polygons), np.int32)
    mesh.polygons.foreach_get("loop_total", sizes)
    if sizes.size and sizes.max() <= 4:
        mesh.calc_tangents(uvmap=uv_name)
        tangents = np.empty((corners, 4), np.float32)
        xyz = np.empty(corners * 3, np.float32)
        mesh.loops.foreach_get("tangent", xyz)
        sign = np.empty(corners, np.float32)
        mesh.loops.foreach_get("bitangent_sign", sign)
        mesh.free_tangents()
        tangents[:, :3], tangents[:, 3] = xyz.reshape(-1, 3), sign
        return _finite(tangents)
    return _finite(triangle_tangents(*_mesh_arrays(mesh, uv_name)))


def _mesh_arrays(mesh, uv_name: str):
    """triangle_tangents' inputs, read as the mesh cache reads a mesh (mesh_read.read_mesh), with the UV
    map `uv_name` in place of the render one."""
    raw = read_mesh(mesh)
    uvs = raw.uvs
    if uv_name != raw.uv_map:
        uvs = np.empty(len(raw.corner_verts) * 2, np.float32)
        mesh.uv_layers[uv_name].uv.foreach_get("vector", uvs)
        uvs = uvs.reshape(-1, 2)
    return raw.positions[raw.corner_verts], raw.normals, uvs, raw.tri_corners, raw.corner_verts


def triangle_tangents(positions, normals, uvs, triangles, corner_verts) -> np.ndarray:
    """MikkTSpace's construction without its splitting rules: each triangle's tangent and bitangent
    from its UV gradients, summed at its corners weighted by the corner's angle, over the corners that
    share a vertex, a normal and a UV; then made orthogonal to the corner normal, the sign that of the
    bitangent against N x T. (corners, 4) float64 (NO_TANGENT where the UVs give no direction)."""
    positions, uvs = np.asarray(positions, np.float64), np.asarray(uvs, np.float64)
    normals = np.asarray(normals, np.float64)
    p = positions[triangles]  # (t, 3, 3)
    w = uvs[triangles]  # (t, 3, 2)
    e1, e2 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    d1, d2 = w[:, 1] - w[:, 0], w[:, 2] - w[:, 0]
    det = d1[:, 0] * d2[:, 1] - d2[:, 0] * d1[:, 1]
    inverse = np.divide(1.0, det, out=np.zeros_like(det), where=np.abs(det) > 1e-20)[:, None]
    tangent = (e1 * d2[:, 1:2] - e2 * d1[:, 1:2]) * inverse
    bitangent = (e2 * d1[:, 0:1] - e1 * d2[:, 0:1]) * inverse
    angles = _corner_angles(p)  # (t, 3)
    groups = _corner_groups(normals, uvs, corner_verts)
    count = int(groups.max()) + 1 if groups.size else 0
    t_sum = np.zeros((count, 3))
    b_sum = np.zeros((count, 3))
    for k in range(3):  # three corners a triangle: a fixed loop, vectorised over the triangles
        g = groups[triangles[:, k]]
        np.add.at(t_sum, g, _unit(tangent) * angles[:, k:k + 1])
        np.add.at(b_sum, g, _unit(bitangent) * angles[:, k:k + 1])
    t, b = t_sum[groups], b_sum[groups]
    n = _unit(normals)
    t = _unit(t - n * np.sum(n * t, axis=1, keepdims=True))
    sign = np.where(np.sum(np.cross(n, t) * b, axis=1) < 0.0, -1.0, 1.0)
    out = np.concatenate([t, sign[:, None]], axis=1)
    out[np.linalg.norm(t, axis=1) == 0.0] = NO_TANGENT
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.divide(v, length, out=np.zeros_like(v), where=length > 0.0)


def _corner_angles(p: np.ndarray) -> np.ndarray:
    """(t, 3) the angle at each corner of (t, 3, 3) triangles (0 for a degenerate one)."""
    out = np.empty(p.shape[:2])
    for k in range(3):
        a, b = _unit(p[:, (k + 1) % 3] - p[:, k]), _unit(p[:, (k + 2) % 3] - p[:, k])
        out[:, k] = np.arccos(np.clip(np.sum(a * b, axis=1), -1.0, 1.0))
    return out


def _corner_groups(normals: np.ndarray, uvs: np.ndarray, corner_verts: np.ndarray) -> np.ndarray:
    """A group per set of corners at one vertex with the same normal and UV (float32-exact)."""
    key = np.concatenate([corner_verts[:, None].astype(np.float64), normals.astype(np.float32).astype(np.float64),
                          uvs.astype(np.float32).astype(np.float64)], axis=1)
    return np.unique(key, axis=0, return_inverse=True)[1].ravel()


def _finite(tangents: np.ndarray) -> np.ndarray:
    """float32, a non-finite row replaced by NO_TANGENT (no NaN reaches a shader)."""
    tangents = np.asarray(tangents, np.float32)
    tangents[~np.isfinite(tangents).all(axis=1)] = NO_TANGENT
    return np.ascontiguousarray(tangents)
