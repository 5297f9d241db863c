"""Mesh extraction (foreach_get + numpy) and GPU upload, cached per object.

An entry is re-extracted only when its geometry generation (bumped by the
depsgraph handlers in `handlers.py`) or its shape signature changed, so a static
scene is extracted and uploaded once.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gpu
import numpy as np


@dataclass
class MeshArrays:
    """Per-corner vertex data and per-material triangle lists of one evaluated mesh."""

    corner_positions: np.ndarray  # (corners, 3) float32
    corner_normals: np.ndarray  # (corners, 3) float32
    corner_uvs: np.ndarray  # (corners, 2) float32
    triangles_by_material: dict[int, np.ndarray]  # material index -> (n, 3) int32 corner indices
    vertex_positions: np.ndarray  # (verts, 3) float32, for the wireframe
    edges: np.ndarray  # (edges, 2) int32 vertex indices
    dropped_triangles: int  # triangles with a non-finite corner
    dropped_edges: int
    bounds: np.ndarray  # (2, 3) object-space min/max of finite positions (zeros when empty)
    corner_vertices: np.ndarray | None = None  # (corners,) mesh vertex of each corner

    _smooth_normals: np.ndarray | None = None

    @property
    def triangle_count(self) -> int:
        return sum(len(t) for t in self.triangles_by_material.values())

    def smooth_corner_normals(self) -> np.ndarray:
        """(corners, 3) unit normals averaged over every corner at the same position, so a
        hull pushed out along them has no gaps at hard edges (a cube's corners). Computed on
        first use only: just outlined objects pay for it."""
        if self._smooth_normals is None:
            self._smooth_normals = _smooth_normals(self.corner_positions, self.corner_normals, self.bounds)
        return self._smooth_normals


def coincident_groups(points: np.ndarray, step: float, labels=None) -> tuple[np.ndarray, np.ndarray]:
    """(first point of each group, group of each point): points that round to the same cell of a
    grid of `step` are one; integer `labels` keep points with different labels apart."""
    keys = np.round(points.astype(np.float64) / step).astype(np.int64)
    if labels is not None:
        keys = np.column_stack([labels, keys])
    _, first, group = np.unique(keys, axis=0, return_index=True, return_inverse=True)
    return first, group.reshape(-1)


def _smooth_normals(positions: np.ndarray, normals: np.ndarray, bounds: np.ndarray) -> np.ndarray:
    if len(positions) == 0:
        return np.zeros((0, 3), np.float32)
    # Positions closer than 1e-6 of the object's size are "the same" (split vertices, seams).
    _, group = coincident_groups(positions, max(float(np.abs(bounds).max()), 1e-12) * 1e-6)
    unit = normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-20)
    sums = np.zeros((group.max() + 1, 3))
    np.add.at(sums, group, unit)
    smooth = sums[group]
    length = np.linalg.norm(smooth, axis=1, keepdims=True)
    return np.where(length > 1e-6, smooth / np.maximum(length, 1e-20), unit).astype(np.float32)


def extract_mesh(mesh) -> MeshArrays:
    """Read a mesh with foreach_get; never a Python loop per vertex."""
    mesh.calc_loop_triangles()
    n_verts, n_corners, n_tris, n_edges = len(mesh.vertices), len(mesh.loops), len(mesh.loop_triangles), len(mesh.edges)

    positions = np.empty(n_verts * 3, np.float32)
    if n_verts:
        mesh.attributes["position"].data.foreach_get("vector", positions)
    positions = positions.reshape(-1, 3)

    corner_verts = np.empty(n_corners, np.int32)
    mesh.loops.foreach_get("vertex_index", corner_verts)
    normals = np.empty(n_corners * 3, np.float32)
    if n_corners:
        mesh.corner_normals.foreach_get("vector", normals)
    normals = normals.reshape(-1, 3)

    uvs = np.zeros(n_corners * 2, np.float32)
    uv_layer = mesh.uv_layers.active
    if uv_layer is not None and n_corners:
        uv_layer.uv.foreach_get("vector", uvs)
    uvs = uvs.reshape(-1, 2)

    tri_corners = np.empty(n_tris * 3, np.int32)
    mesh.loop_triangles.foreach_get("loops", tri_corners)
    tri_corners = tri_corners.reshape(-1, 3)
    tri_materials = np.empty(n_tris, np.int32)
    mesh.loop_triangles.foreach_get("material_index", tri_materials)

    edges = np.empty(n_edges * 2, np.int32)
    mesh.edges.foreach_get("vertices", edges)
    edges = edges.reshape(-1, 2)

    finite_vertex = np.isfinite(positions).all(axis=1)
    corner_positions = positions[corner_verts] if n_corners else np.zeros((0, 3), np.float32)
    finite_corner = finite_vertex[corner_verts] if n_corners else np.zeros(0, bool)
    keep_tri = finite_corner[tri_corners].all(axis=1) if n_tris else np.zeros(0, bool)
    keep_edge = finite_vertex[edges].all(axis=1) if n_edges else np.zeros(0, bool)

    # Non-finite values must never reach a shader: zero them (their triangles are dropped).
    corner_positions = np.where(np.isfinite(corner_positions), corner_positions, 0.0).astype(np.float32)
    vertex_positions = np.where(np.isfinite(positions), positions, 0.0).astype(np.float32)
    normals = np.where(np.isfinite(normals), normals, 0.0).astype(np.float32)
    uvs = np.where(np.isfinite(uvs), uvs, 0.0).astype(np.float32)

    kept = tri_corners[keep_tri]
    kept_materials = tri_materials[keep_tri]
    by_material = {int(m): np.ascontiguousarray(kept[kept_materials == m]) for m in np.unique(kept_materials)}

    bounds = bounds_of(positions[finite_vertex])
    return MeshArrays(
        corner_positions=corner_positions,
        corner_normals=normals,
        corner_uvs=uvs,
        triangles_by_material=by_material,
        vertex_positions=vertex_positions,
        edges=np.ascontiguousarray(edges[keep_edge]),
        dropped_triangles=int(n_tris - keep_tri.sum()),
        dropped_edges=int(n_edges - keep_edge.sum()),
        bounds=bounds.astype(np.float32),
        corner_vertices=corner_verts,
    )


def bounds_of(points: np.ndarray) -> np.ndarray:
    """(2, 3) min and max of (n, 3) points, zeros when empty. Reduced along contiguous rows:
    numpy's min(axis=0) over an (n, 3) float32 array is ~10x slower (measured 2 ms for 58k points)."""
    if len(points) == 0:
        return np.zeros((2, 3), np.float32)
    columns = np.ascontiguousarray(points.T)
    return np.stack([columns.min(axis=1), columns.max(axis=1)]).astype(np.float32)


def _vertex_buffer(attributes: dict[str, np.ndarray]) -> gpu.types.GPUVertBuf:
    fmt = gpu.types.GPUVertFormat()
    for name, values in attributes.items():
        fmt.attr_add(id=name, comp_type="F32", len=values.shape[1], fetch_mode="FLOAT")
    count = len(next(iter(attributes.values())))
    vbo = gpu.types.GPUVertBuf(fmt, count)
    for name, values in attributes.items():
        vbo.attr_fill(name, np.ascontiguousarray(values, dtype=np.float32))
    return vbo


@dataclass
class MeshGPU:
    """GPU buffers of one mesh: one vertex buffer, one batch per material, and, made on first
    use, an edge batch (wireframe) and hull batches over the same vertex and index buffers
    (outlined objects)."""

    triangle_batches: dict[int, gpu.types.GPUBatch] = field(default_factory=dict)
    bytes_uploaded: int = 0
    vertex_buffer: gpu.types.GPUVertBuf | None = None
    index_buffers: dict[int, gpu.types.GPUIndexBuf] = field(default_factory=dict)
    hull_batches: dict[int, gpu.types.GPUBatch] | None = None
    _edge_batch: gpu.types.GPUBatch | None = None

    def edge_batch(self, arrays: MeshArrays) -> gpu.types.GPUBatch | None:
        """Lines over the mesh's vertices (None without edges); uploaded when first drawn."""
        if self._edge_batch is None and len(arrays.edges):
            vbo = _vertex_buffer({"pos": arrays.vertex_positions})
            ibo = gpu.types.GPUIndexBuf(type="LINES", seq=arrays.edges)
            self._edge_batch = gpu.types.GPUBatch(type="LINES", buf=vbo, elem=ibo)
            self.bytes_uploaded += len(arrays.vertex_positions) * 12 + len(arrays.edges) * 8
        return self._edge_batch

    def outline_batches(self, arrays: MeshArrays) -> dict[int, gpu.types.GPUBatch]:
        """The same vertex and index buffers plus one buffer of smoothed normals (`hull`)."""
        if self.hull_batches is None:
            hull = _vertex_buffer({"hull": arrays.smooth_corner_normals()})
            self.hull_batches = {}
            for material, ibo in self.index_buffers.items():
                batch = gpu.types.GPUBatch(type="TRIS", buf=self.vertex_buffer, elem=ibo)
                batch.vertbuf_add(hull)
                self.hull_batches[material] = batch
            self.bytes_uploaded += len(arrays.corner_positions) * 12
        return self.hull_batches


def upload_mesh(arrays: MeshArrays) -> MeshGPU:
    result = MeshGPU()
    if arrays.triangle_count:
        vbo = _vertex_buffer({"pos": arrays.corner_positions, "nor": arrays.corner_normals, "uv": arrays.corner_uvs})
        result.vertex_buffer = vbo
        for material, tris in arrays.triangles_by_material.items():
            ibo = gpu.types.GPUIndexBuf(type="TRIS", seq=tris)
            result.index_buffers[material] = ibo
            result.triangle_batches[material] = gpu.types.GPUBatch(type="TRIS", buf=vbo, elem=ibo)
        result.bytes_uploaded += len(arrays.corner_positions) * 32 + arrays.triangle_count * 12
    return result


@dataclass
class CacheEntry:
    signature: tuple
    arrays: MeshArrays
    gpu: MeshGPU | None = None
    tessellated: dict = field(default_factory=dict)  # settings -> CacheEntry of the subdivided mesh


def tessellated_arrays(arrays: MeshArrays, settings: tuple) -> MeshArrays:
    """The subdivided mesh as drawable arrays (its own corners; every triangle edge for the wireframe)."""
    from .tessellation import tessellate

    result = tessellate(arrays, *settings)
    by_material = {int(m): result.triangles[start:end] for m, start, end in result.material_ranges}
    edges = np.take(result.triangles, [0, 1, 1, 2, 2, 0], axis=1).reshape(-1, 2)
    positions = result.positions
    return MeshArrays(
        corner_positions=positions, corner_normals=result.normals, corner_uvs=result.uvs,
        triangles_by_material=by_material, vertex_positions=positions, edges=edges,
        dropped_triangles=0, dropped_edges=0, bounds=bounds_of(positions),
        corner_vertices=np.arange(len(positions)),
    )


class MeshCache:
    """Extracted arrays and GPU buffers keyed by (depsgraph mode, object session_uid).

    session_uid, unlike a name, is never reused within a session: a new object that
    takes a deleted object's name does not inherit its cached mesh.
    """

    def __init__(self) -> None:
        self._entries: dict[tuple, CacheEntry] = {}
        self._geometry_generation: dict[str, int] = {}
        self.extracted_this_frame: list[str] = []
        self.uploaded_this_frame: list[str] = []
        self.tessellated_this_frame: list[str] = []
        self._used_this_frame: set[tuple] = set()

    def mark_geometry_changed(self, id_uid: int) -> None:
        """Called from depsgraph handlers for every object or mesh whose geometry changed."""
        self._geometry_generation[id_uid] = self._geometry_generation.get(id_uid, 0) + 1

    def begin_frame(self) -> None:
        self.tessellated_this_frame = []
        self.extracted_this_frame = []
        self.uploaded_this_frame = []
        self._used_this_frame = set()

    def arrays_for(self, key: tuple, object_eval, extra_signature: tuple = ()) -> CacheEntry | None:
        """Cached or freshly extracted arrays for an evaluated mesh-like object (None: no mesh)."""
        original = object_eval.original
        data_uid = original.data.session_uid if original.data is not None else 0
        generation = (data_uid, self._geometry_generation.get(original.session_uid, 0),
                      self._geometry_generation.get(data_uid, 0))
        self._used_this_frame.add(key)
        entry = self._entries.get(key)
        signature = (generation, extra_signature, _shape_signature(object_eval))
        if entry is not None and entry.signature == signature:
            return entry
        mesh = object_eval.to_mesh()
        if mesh is None:
            return None
        try:
            arrays = extract_mesh(mesh)
        finally:
            object_eval.to_mesh_clear()
        entry = CacheEntry(signature=signature, arrays=arrays)
        self._entries[key] = entry
        self.extracted_this_frame.append(original.name)
        return entry

    def tessellated(self, entry: CacheEntry, settings: tuple, name: str) -> CacheEntry:
        """The entry's mesh subdivided with `settings` (edge, inside, partitioning, surface):
        re-used while neither the mesh nor the settings change; only the latest is kept."""
        result = entry.tessellated.get(settings)
        if result is None:
            result = CacheEntry(signature=entry.signature + (settings,), arrays=tessellated_arrays(entry.arrays, settings))
            entry.tessellated = {settings: result}
            self.tessellated_this_frame.append(name)
        return result

    def gpu_for(self, entry: CacheEntry, name: str) -> MeshGPU:
        if entry.gpu is None:
            entry.gpu = upload_mesh(entry.arrays)
            self.uploaded_this_frame.append(name)
        return entry.gpu

    def end_frame(self, mode: str) -> None:
        """Drop entries of this depsgraph mode that the frame did not use (deleted or hidden objects)."""
        for key in [k for k in self._entries if k[0] == mode and k not in self._used_this_frame]:
            del self._entries[key]

    def clear(self) -> None:
        self._entries.clear()
        self._geometry_generation.clear()


def _shape_signature(object_eval) -> tuple:
    """Counts that change whenever topology changes (a cheap guard besides the handlers)."""
    if object_eval.type != "MESH":
        # Curves and text: their mesh only exists through to_mesh; rely on generations.
        return (object_eval.type,)
    data = object_eval.data
    return (len(data.vertices), len(data.loops), len(data.polygons), len(data.edges))
