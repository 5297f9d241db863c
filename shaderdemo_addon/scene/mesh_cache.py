"""Mesh extraction (foreach_get + numpy) and GPU upload, cached by what the mesh is.

Identity and invalidation (docs/architecture.md: The pipeline):
- An entry is keyed by `MeshSource.key`: (depsgraph mode, or "ANY" when the object's
  mesh cannot differ between viewport and render; the original object; the index of the
  geometry among that object's distinct evaluated meshes this frame: 0 for an object's own
  mesh, 1, 2, ... for each Geometry Nodes instance geometry it generates, in the depsgraph's
  deterministic order).
- It is valid while no geometry *edit* of the IDs it depends on was reported (depsgraph
  updates: `mark_edited`) and, for geometry that changes with time, while the frame is the
  one it was extracted at. Time dependence is learned from frame changes (`frame_changed`):
  what a frame change reports as a geometry update is time-dependent; everything else in
  that scene is not, so static meshes are reused at every frame.
- Entries unused for a while (a deleted object, a scene no longer rendered) are freed.
"""

from __future__ import annotations

import hashlib
import itertools
import time
from dataclasses import dataclass, field

import gpu
import numpy as np

from ..core.cache_lifetime import KeptForAWhile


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

    _weld: tuple[np.ndarray, np.ndarray] | None = None
    _smooth_normals: np.ndarray | None = None
    _hull: dict | None = None

    @property
    def triangle_count(self) -> int:
        return sum(len(t) for t in self.triangles_by_material.values())

    def smooth_corner_normals(self) -> np.ndarray:
        """(corners, 3) unit normals averaged over every corner at the same position (the shape
        normals of smooth tessellation). Computed on first use only."""
        if self._smooth_normals is None:
            group, unit = self._welded()
            self._smooth_normals = _normalised_group_sums(group, unit, unit)
        return self._smooth_normals

    def hull_attributes(self) -> dict[str, np.ndarray]:
        """The outline hull's per-corner vertex attributes (see hull_attributes); only outlined
        objects pay for them, once."""
        if self._hull is None:
            self._hull = hull_attributes(*self._welded())
        return self._hull

    def _welded(self) -> tuple[np.ndarray, np.ndarray]:
        """(group of each corner: corners at one position, unit corner normals)."""
        if self._weld is None:
            self._weld = weld_corners(self.corner_normals, self.bounds, self.vertex_positions, self.corner_vertices)
        return self._weld


def coincident_groups(points: np.ndarray, step: float, labels=None) -> tuple[np.ndarray, np.ndarray]:
    """(first point of each group, group of each point): points that round to the same cell of a
    grid of `step` are one; integer `labels` keep points with different labels apart.

    Groups are numbered in lexicographic order of (label, x, y, z) cell, as np.unique(axis=0)
    would, but sorted as one int64 per point when the cells span under 2^21 per axis (the
    usual case: a 1e-6 step of the object's size), else with one stable lexsort."""
    keys = np.round(points.astype(np.float64) / step).astype(np.int64)
    if labels is not None:
        keys = np.column_stack([np.asarray(labels, dtype=np.int64), keys])
    if len(keys) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    keys -= keys.min(axis=0)
    if keys.shape[1] == 3 and keys.max() < 1 << 21:
        packed = (keys[:, 0] << 42) | (keys[:, 1] << 21) | keys[:, 2]
        order = np.argsort(packed, kind="stable")
        ordered = packed[order]
        starts = np.empty(len(keys), bool)
        starts[0] = True
        starts[1:] = ordered[1:] != ordered[:-1]
    else:
        order = np.lexsort(keys.T[::-1])  # the last key given is the primary one
        ordered = keys[order]
        starts = np.empty(len(keys), bool)
        starts[0] = True
        starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    group = np.empty(len(keys), np.int64)
    group[order] = np.cumsum(starts) - 1
    return order[starts], group  # a stable sort: each group's first index is its smallest


HULL_PUSH_CAP = 4.0  # most widths a hull corner moves: faces at 75.5 degrees or more to its push fold back


def weld_corners(normals: np.ndarray, bounds: np.ndarray, vertex_positions: np.ndarray,
                 corner_vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(group of each corner, unit corner normals). Corners are welded through their vertices:
    the vertices (6x fewer than corners on a triangle mesh) are grouped by position, and each
    corner takes its vertex's group."""
    if len(normals) == 0:
        return np.zeros(0, np.int64), np.zeros((0, 3), np.float32)
    # Positions closer than 1e-6 of the object's size are "the same" (split vertices, seams).
    _first, vertex_group = coincident_groups(vertex_positions, max(float(np.abs(bounds).max()), 1e-12) * 1e-6)
    unit = (normals / np.maximum(np.sqrt(np.einsum("ij,ij->i", normals, normals)), 1e-20)[:, None]).astype(np.float32)
    return vertex_group[corner_vertices], unit


def _group_sums(group: np.ndarray, vectors: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """(unit sum of `vectors` per group, whether they cancel: opposite normals, a sheet's two sides)."""
    sums = np.stack([np.bincount(group, weights=vectors[:, axis], minlength=count) for axis in range(3)], axis=1)
    length = np.sqrt(np.einsum("ij,ij->i", sums, sums))
    return (sums / np.maximum(length, 1e-20)[:, None]).astype(np.float32), length <= 1e-6


def _normalised_group_sums(group: np.ndarray, vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Per corner: the unit sum of `vectors` over its group, or `fallback` where they cancel."""
    if len(group) == 0:
        return np.zeros((0, 3), np.float32)
    sums, cancelled = _group_sums(group, vectors, int(group.max()) + 1)
    result, cancelled = sums[group], cancelled[group]
    result[cancelled] = fallback[cancelled]
    return result


HULL_PUSH_CAP = 4.0  # most widths a hull corner moves: faces at 75.5 degrees or more to its push fold back
HULL_FACE_SLOTS = 3  # distinct normals a hull corner carries for the screen-space mitre


def hull_attributes(group: np.ndarray, unit: np.ndarray) -> dict[str, np.ndarray]:
    """Per corner, what effects/outline/outline_vert.glsl needs to push an inverted hull out by the width
    asked on every silhouette edge, with no gaps (every corner at a position gets the same):

    - `hull` (xyz, w): the average of the *distinct* normals at the position (each once: averaging
      every corner leans towards the side with more corners, as at a cylinder's rim) and 1 / the
      smallest cosine between it and them (capped at HULL_PUSH_CAP), so pushing by that many
      widths offsets every face there by one width: the push off the silhouette.
    - `hull_a` (xyz: first distinct normal, w: how many there are, 0 when over HULL_FACE_SLOTS),
      `hull_b`, `hull_c`: the distinct normals, from which the shader finds the silhouette edges
      through the corner (a front and a back face: the edge runs along their cross product) and
      mitres their screen-space offsets, so the outline is the width asked in pixels whatever
      the angle between the faces and the view (a 3D mitre alone is up to sqrt(2) wider on a cube).

    Everything is computed per group over the distinct normals, then gathered once per corner.
    """
    if len(unit) == 0:
        empty4, empty3 = np.zeros((0, 4), np.float32), np.zeros((0, 3), np.float32)
        return {"hull": empty4, "hull_a": empty4, "hull_b": empty3, "hull_c": empty3}
    groups = int(group.max()) + 1
    quantised = np.round((unit.astype(np.float64) + 1.0) * 1000.0).astype(np.int64)  # 0..2000: 11 bits each
    keys = (group << 33) | (quantised[:, 0] << 22) | (quantised[:, 1] << 11) | quantised[:, 2]
    _, distinct = np.unique(keys, return_index=True)  # sorted by key: by group first
    owner, normal = group[distinct], unit[distinct]
    direction, cancelled = _group_sums(owner, normal, groups)
    count = np.bincount(owner, minlength=groups)
    starts = np.concatenate([[0], np.cumsum(count)[:-1]])
    lowest = np.minimum.reduceat(np.einsum("ij,ij->i", direction[owner], normal), starts)  # every group has one
    table = np.zeros((groups, 14), np.float32)  # direction, push, three normals with the count after the first
    table[:, :3] = direction
    table[:, 3] = 1.0 / np.clip(lowest, 1.0 / HULL_PUSH_CAP, 1.0)
    table[:, 7] = np.where(count <= HULL_FACE_SLOTS, count, 0)
    rank = np.arange(len(distinct)) - starts[owner]
    for slot, columns in enumerate((slice(4, 7), slice(8, 11), slice(11, 14))):
        chosen = rank == slot
        table[owner[chosen], columns] = normal[chosen]
    per_corner = table[group]
    lost = cancelled[group]  # two-sided sheets: each corner keeps its own normal, pushed one width
    if lost.any():
        per_corner[lost, :3], per_corner[lost, 3], per_corner[lost, 7] = unit[lost], 1.0, 0.0
    return {"hull": per_corner[:, 0:4], "hull_a": per_corner[:, 4:8], "hull_b": per_corner[:, 8:11],
            "hull_c": per_corner[:, 11:14]}


@dataclass
class RawMesh:
    """What Blender's mesh holds, read with foreach_get: the input of a MeshArrays, and of the
    fingerprint that tells whether a mesh reported as changed really is."""

    positions: np.ndarray  # (verts, 3) float32
    corner_verts: np.ndarray  # (corners,) int32
    normals: np.ndarray  # (corners, 3) float32
    uvs: np.ndarray  # (corners, 2) float32
    tri_faces: np.ndarray  # (tris,) int32: the face each loop triangle splits
    tri_materials: np.ndarray  # (tris,) int32
    edges: np.ndarray  # (edges, 2) int32
    tri_corners: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), np.int32))  # read_triangles

    def fingerprint(self) -> bytes:
        """A SHA-256 digest of everything a MeshArrays is made of (triangles by the faces they
        split, which is what they depend on besides the positions). SHA-256 runs at ~1.1 GB/s
        here (SHA extensions), blake2b at 0.75: 2M triangles' arrays hash in ~110 ms."""
        digest = hashlib.sha256()
        for part in (self.positions, self.corner_verts, self.normals, self.uvs, self.tri_faces, self.tri_materials,
                     self.edges):
            digest.update(np.ascontiguousarray(part).data)
            digest.update(len(part).to_bytes(8, "little"))
        return digest.digest()


def _read(collection_or_attribute, prop: str, count: int, dtype) -> np.ndarray:
    values = np.empty(count, dtype)
    if count:
        collection_or_attribute.foreach_get(prop, values)
    return values


def read_mesh(mesh, triangles: bool = True) -> RawMesh:
    """Read a mesh with foreach_get, through the attribute API where Blender has one (15-600x
    faster than the per-element RNA collections: 0.03 vs 12.6 ms for 246k corner vertices).
    triangles=False skips the loop-triangle corners, which only extraction needs."""
    mesh.calc_loop_triangles()
    n_verts, n_corners, n_tris, n_edges = len(mesh.vertices), len(mesh.loops), len(mesh.loop_triangles), len(mesh.edges)
    attributes = mesh.attributes
    position = attributes.get("position")  # absent from a mesh with no vertices
    positions = (_read(position.data, "vector", n_verts * 3, np.float32) if position is not None
                 else np.zeros(0, np.float32)).reshape(-1, 3)
    corner_vert = attributes.get(".corner_vert")
    corner_verts = (_read(corner_vert.data, "value", n_corners, np.int32) if corner_vert is not None
                    else _read(mesh.loops, "vertex_index", n_corners, np.int32))
    edge_verts = attributes.get(".edge_verts")
    edges = (_read(edge_verts.data, "value", n_edges * 2, np.int32) if edge_verts is not None
             else _read(mesh.edges, "vertices", n_edges * 2, np.int32)).reshape(-1, 2)
    normals = _read(mesh.corner_normals, "vector", n_corners * 3, np.float32).reshape(-1, 3)
    uv_layer = mesh.uv_layers.active
    uvs = (_read(uv_layer.uv, "vector", n_corners * 2, np.float32) if uv_layer is not None
           else np.zeros(n_corners * 2, np.float32)).reshape(-1, 2)
    tri_faces = _read(mesh.loop_triangle_polygons, "value", n_tris, np.int32)
    face_material = attributes.get("material_index")
    tri_materials = (_read(face_material.data, "value", len(mesh.polygons), np.int32)[tri_faces]
                     if face_material is not None and face_material.domain == "FACE" else np.zeros(n_tris, np.int32))
    raw = RawMesh(positions, corner_verts, normals, uvs, tri_faces, tri_materials, edges)
    if triangles:
        read_triangles(mesh, raw)
    return raw


def read_triangles(mesh, raw: RawMesh) -> None:
    """The loop triangles' corners (the slowest read: no attribute API for them)."""
    raw.tri_corners = _read(mesh.loop_triangles, "loops", len(raw.tri_faces) * 3, np.int32).reshape(-1, 3)


def extract_mesh(mesh) -> MeshArrays:
    """Read a mesh with foreach_get; never a Python loop per vertex."""
    return arrays_from_raw(read_mesh(mesh))


def arrays_from_raw(raw: RawMesh) -> MeshArrays:
    """Drawable arrays: per-corner data, triangles by material, NaN/Inf kept out of shaders."""
    positions, corner_verts, normals, uvs = raw.positions, raw.corner_verts, raw.normals, raw.uvs
    tri_corners, tri_materials, edges = raw.tri_corners, raw.tri_materials, raw.edges
    n_corners, n_tris, n_edges = len(corner_verts), len(tri_corners), len(edges)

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
        """The same vertex and index buffers plus one buffer of hull attributes (hull_attributes)."""
        if self.hull_batches is None:
            hull = _vertex_buffer(arrays.hull_attributes())
            self.hull_batches = {}
            for material, ibo in self.index_buffers.items():
                batch = gpu.types.GPUBatch(type="TRIS", buf=self.vertex_buffer, elem=ibo)
                batch.vertbuf_add(hull)
                self.hull_batches[material] = batch
            self.bytes_uploaded += len(arrays.corner_positions) * 56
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


_versions = itertools.count(1)


@dataclass
class CacheEntry:
    signature: tuple  # edit generations of the IDs it depends on, and its shape counts
    arrays: MeshArrays
    fingerprint: bytes = b""  # RawMesh.fingerprint of what it was made from
    gpu: MeshGPU | None = None
    tessellated: dict = field(default_factory=dict)  # settings -> CacheEntry of the subdivided mesh
    version: int = field(default_factory=lambda: next(_versions))  # unique per extraction: what shadow keys use
    frame: tuple = ()  # (frame, subframe) it was extracted at
    scene: int = 0  # session_uid of the scene it was extracted for
    epoch: int = 0  # that scene's frame-change count at extraction
    name: str = ""
    last_used: tuple = (0, 0.0)  # KeptForAWhile.use_stamp()


@dataclass(frozen=True)
class MeshSource:
    """Which evaluated mesh an object instance draws, and what its content depends on."""

    key: tuple  # (mode or "ANY", original object session_uid, geometry index)
    depends_on: tuple  # session_uids (object, its data) whose geometry edits invalidate the mesh
    frame: tuple  # (frame, subframe) of the depsgraph
    scene: int  # session_uid of the depsgraph's scene
    name: str  # for statistics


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


class MeshCache(KeptForAWhile):
    """Extracted arrays and GPU buffers keyed by MeshSource.key (see the module docstring).

    session_uid, unlike a name, is never reused within a session: a new object that
    takes a deleted object's name does not inherit its cached mesh. Unused entries go after a
    while (KeptForAWhile), an entry of a deleted object at once.
    """

    def __init__(self) -> None:
        super().__init__()
        self._entries: dict[tuple, CacheEntry] = {}
        self._edit_generation: dict[int, int] = {}
        self._time_dependent: dict[int, set[int]] = {}  # scene -> ids a frame change updates
        self._frame_epoch: dict[int, int] = {}  # scene -> frame changes seen
        self.extracted_this_frame: list[str] = []
        self.uploaded_this_frame: list[str] = []
        self.tessellated_this_frame: list[str] = []
        self.verified_this_frame: list[str] = []

    def mark_edited(self, id_uid: int) -> None:
        """A depsgraph reported a geometry edit of this object or mesh (not a frame change)."""
        self._edit_generation[id_uid] = self._edit_generation.get(id_uid, 0) + 1

    def frame_changed(self, scene_uid: int, updated_uids) -> None:
        """A frame change of an existing depsgraph updated these IDs' geometry: they are the
        scene's time-dependent geometry; all its other meshes are the same at every frame."""
        self._frame_epoch[scene_uid] = self._frame_epoch.get(scene_uid, 0) + 1
        self._time_dependent[scene_uid] = set(updated_uids)

    def begin_frame(self) -> None:
        super().begin_frame()
        self.tessellated_this_frame = []
        self.extracted_this_frame = []
        self.uploaded_this_frame = []
        self.verified_this_frame = []

    def _valid(self, entry: CacheEntry, source: MeshSource, signature: tuple) -> bool:
        if entry.signature != signature:
            return False
        if entry.frame == source.frame:
            return True
        # Another frame: reusable if a frame change of this scene was seen since the
        # extraction and did not report this geometry as changing with time.
        time_dependent = self._time_dependent.get(source.scene, ())
        return (entry.scene == source.scene and self._frame_epoch.get(source.scene, 0) > entry.epoch
                and not any(uid in time_dependent for uid in source.depends_on))

    def arrays_for(self, source: MeshSource, object_eval) -> CacheEntry | None:
        """Cached or freshly extracted arrays for an evaluated mesh-like object (None: no mesh).

        An entry in doubt (an edit was reported, or another frame of time-dependent geometry)
        is compared by fingerprint first: Blender reports a geometry update for every property
        change of an object, ours included, and most of those change nothing."""
        signature = (tuple(self._edit_generation.get(uid, 0) for uid in source.depends_on),
                     _shape_signature(object_eval))
        entry = self._entries.get(source.key)
        if entry is None or not self._valid(entry, source, signature):
            mesh = object_eval.to_mesh()
            if mesh is None:
                return None
            try:
                raw = read_mesh(mesh, triangles=False)
                fingerprint = raw.fingerprint()
                if entry is not None and entry.fingerprint == fingerprint:
                    self.verified_this_frame.append(source.name)
                else:
                    read_triangles(mesh, raw)
                    entry = CacheEntry(signature=signature, arrays=arrays_from_raw(raw), fingerprint=fingerprint,
                                       name=source.name)
                    self._entries[source.key] = entry
                    self.extracted_this_frame.append(source.name)
            finally:
                object_eval.to_mesh_clear()
            entry.signature, entry.frame, entry.scene = signature, source.frame, source.scene
            entry.epoch = self._frame_epoch.get(source.scene, 0)
        entry.last_used = self.use_stamp()
        return entry

    def tessellated(self, entry: CacheEntry, settings: tuple, name: str) -> CacheEntry:
        """The entry's mesh subdivided with `settings` (edge, inside, partitioning, surface):
        re-used while neither the mesh nor the settings change; only the latest is kept."""
        result = entry.tessellated.get(settings)
        if result is None:
            result = CacheEntry(signature=entry.signature + (settings,), arrays=tessellated_arrays(entry.arrays, settings),
                                name=name)
            entry.tessellated = {settings: result}
            self.tessellated_this_frame.append(name)
        return result

    def gpu_for(self, entry: CacheEntry, name: str) -> MeshGPU:
        if entry.gpu is None:
            entry.gpu = upload_mesh(entry.arrays)
            self.uploaded_this_frame.append(name)
        return entry.gpu

    def end_frame(self, live_object_uids) -> None:
        """Free entries unused for `keep_frames` frames and `keep_seconds`, and at once those
        whose object was deleted (`live_object_uids()`: the session_uids that still exist)."""
        unused = [k for k, e in self._entries.items() if not self.used_this_frame(e.last_used)]
        if not unused:
            return
        live = live_object_uids()
        now = time.monotonic()
        for key in unused:
            entry = self._entries[key]
            if key[1] not in live or self.unused_long_enough(entry.last_used, now):
                del self._entries[key]
                self.freed_this_frame.append(entry.name)

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self) -> None:
        self._entries.clear()
        self._edit_generation.clear()
        self._time_dependent.clear()
        self._frame_epoch.clear()


def _shape_signature(object_eval) -> tuple:
    """Counts that change whenever topology changes (a cheap guard besides the handlers)."""
    if object_eval.type != "MESH":
        # Curves and text: their mesh only exists through to_mesh; rely on generations.
        return (object_eval.type,)
    data = object_eval.data
    return (len(data.vertices), len(data.loops), len(data.polygons), len(data.edges))
