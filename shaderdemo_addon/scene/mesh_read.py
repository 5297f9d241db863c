"""Blender's mesh as numpy: read with foreach_get through the attribute API (RawMesh), then made
drawable (MeshArrays: per-corner vertex data, triangles by material, non-finite values kept out).
Takes a bpy mesh but imports no bpy: the arrays are plain numpy from here on."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field

import numpy as np

from .welding import smooth_corner_normals, weld_corners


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
    corner_colors: dict = field(default_factory=dict)  # colour attribute name -> (corners, 4) float32, linear
    default_color: str = ""  # the mesh's render colour attribute (a Color Attribute node without a name)
    uv_map: str = ""  # the name of the UV map corner_uvs holds (the active render one)
    # UV map name ('' the active render one) -> (corners, 4) tangents and bitangent sign, or None when the mesh
    # cannot give them: read for the meshes a tangent-space normal map needs (scene/tangents.py)
    corner_tangents: dict = field(default_factory=dict)

    _weld: tuple[np.ndarray, np.ndarray] | None = None
    _smooth_normals: np.ndarray | None = None
    _counts: tuple = ()  # (corners, edges) once the per-corner arrays were dropped (drop_resident)

    @property
    def triangle_count(self) -> int:
        return sum(len(t) for t in self.triangles_by_material.values())

    @property
    def resident(self) -> bool:
        """Whether the per-corner and per-vertex arrays are in memory (drop_resident)."""
        return self.corner_positions is not None

    @property
    def corner_count(self) -> int:
        return len(self.corner_positions) if self.resident else self._counts[0]

    @property
    def edge_count(self) -> int:
        return len(self.edges) if self.resident else self._counts[1]

    def drop_resident(self) -> None:
        """Drop the per-corner positions, normals and UVs, the vertices, corners' vertices and edges (44
        bytes a corner and more: 84 MB of a 1 M-triangle Suzanne) once their GPU buffers are made and
        nothing this frame reads them (scene/mesh_cache.py reads the mesh again when something does)."""
        self._counts = (self.corner_count, self.edge_count)
        self.corner_positions = self.corner_normals = self.corner_uvs = None
        self.vertex_positions = self.edges = self.corner_vertices = None
        self._weld = self._smooth_normals = None

    @property
    def resident_bytes(self) -> int:
        """The bytes of its arrays in memory (the stats' mesh_cpu_bytes)."""
        arrays = [self.corner_positions, self.corner_normals, self.corner_uvs, self.vertex_positions, self.edges,
                  self.corner_vertices, *self.triangles_by_material.values(), *self.corner_colors.values(),
                  *self.corner_tangents.values()]
        return sum(a.nbytes for a in arrays if a is not None)

    def smooth_corner_normals(self) -> np.ndarray:
        """(corners, 3) unit normals averaged over every corner at the same position (the shape
        normals of smooth tessellation). Computed on first use only."""
        if self._smooth_normals is None:
            self._smooth_normals = smooth_corner_normals(*self.welded())
        return self._smooth_normals

    def welded(self) -> tuple[np.ndarray, np.ndarray]:
        """(group of each corner: corners at one position, unit corner normals): what the smooth
        normals and the outline hull (effects/outline/hull.py) are made from. Computed once."""
        if self._weld is None:
            self._weld = weld_corners(self.corner_normals, self.bounds, self.vertex_positions, self.corner_vertices)
        return self._weld

    def forget_welding(self) -> None:
        """Drop the welded groups and unit normals (12 bytes and 8 a corner: 40 MB for 2M corners)
        once what needed them is made (the outline hull's buffer); welded() makes them again."""
        self._weld = None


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
    colors: dict = field(default_factory=dict)  # point or corner colour attribute name -> (corners, 4) float32
    default_color: str = ""
    uv_map: str = ""  # the name of the UV map `uvs` holds

    def fingerprint(self) -> bytes:
        """A SHA-256 digest of everything a MeshArrays is made of (triangles by the faces they
        split, which is what they depend on besides the positions). SHA-256 runs at ~1.1 GB/s
        here (SHA extensions), blake2b at 0.75: 2M triangles' arrays hash in ~110 ms."""
        digest = hashlib.sha256()
        for part in (self.positions, self.corner_verts, self.normals, self.uvs, self.tri_faces, self.tri_materials,
                     self.edges):
            digest.update(np.ascontiguousarray(part).data)
            digest.update(len(part).to_bytes(8, "little"))
        for name in sorted(self.colors):
            digest.update(name.encode() + b"\0" + self.default_color.encode() + b"\0")
            digest.update(np.ascontiguousarray(self.colors[name]).data)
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
    uv_layer = next((layer for layer in mesh.uv_layers if layer.active_render), mesh.uv_layers.active)  # EEVEE's
    uvs = (_read(uv_layer.uv, "vector", n_corners * 2, np.float32) if uv_layer is not None
           else np.zeros(n_corners * 2, np.float32)).reshape(-1, 2)
    tri_faces = _read(mesh.loop_triangle_polygons, "value", n_tris, np.int32)
    face_material = attributes.get("material_index")
    tri_materials = (_read(face_material.data, "value", len(mesh.polygons), np.int32)[tri_faces]
                     if face_material is not None and face_material.domain == "FACE" else np.zeros(n_tris, np.int32))
    raw = RawMesh(positions, corner_verts, normals, uvs, tri_faces, tri_materials, edges,
                  uv_map=uv_layer.name if uv_layer is not None else "")
    read_colors(mesh, raw)
    if triangles:
        read_triangles(mesh, raw)
    return raw


def read_colors(mesh, raw: RawMesh) -> None:
    """The mesh's point and corner colour attributes per corner, linear (most meshes have none: nothing
    is read). Face and edge colours are not read (a material using one falls back, with a warning)."""
    attributes = getattr(mesh, "color_attributes", ())
    for attribute in attributes:
        if attribute.domain not in {"POINT", "CORNER"} or attribute.name.startswith("."):
            continue
        count = len(mesh.vertices) if attribute.domain == "POINT" else len(raw.corner_verts)
        values = _read(attribute.data, "color", count * 4, np.float32).reshape(-1, 4)
        raw.colors[attribute.name] = values[raw.corner_verts] if attribute.domain == "POINT" else values
    if raw.colors:
        index = attributes.render_color_index
        raw.default_color = attributes[index].name if 0 <= index < len(attributes) else next(iter(raw.colors))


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
        corner_colors={name: np.where(np.isfinite(c), c, 0.0).astype(np.float32) for name, c in raw.colors.items()},
        default_color=raw.default_color,
        uv_map=raw.uv_map,
    )


def bounds_of(points: np.ndarray) -> np.ndarray:
    """(2, 3) min and max of (n, 3) points, zeros when empty. Reduced along contiguous rows:
    numpy's min(axis=0) over an (n, 3) float32 array is ~10x slower (measured 2 ms for 58k points)."""
    if len(points) == 0:
        return np.zeros((2, 3), np.float32)
    columns = np.ascontiguousarray(points.T)
    return np.stack([columns.min(axis=1), columns.max(axis=1)]).astype(np.float32)
