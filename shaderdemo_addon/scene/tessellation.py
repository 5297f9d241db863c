"""CPU tessellation in vectorised numpy, feeding the draw batch (Blender's gpu module has no
hull/domain stages).

Every triangle of an object uses the same edge and inside factors, so the subdivision is
computed once per setting as a *template* in barycentric coordinates and applied to all
triangles at once. Edge points are computed once per mesh edge, from its lower-numbered
vertex, so neighbouring triangles get bit-identical vertices (no cracks); the curved modes
shape the surface with normals averaged over coincident corners, so hard edges stay closed.

Factors are rounded as Direct3D 11's partitioning modes do: integer (up to the next
integer), pow2 (next power of two), fractional_odd / fractional_even (next odd / even
segment count, with two shorter segments that grow continuously with the factor).
Equal edge and inside counts give a regular grid of n^2 triangles per input triangle;
otherwise the inside grid (n_inside - 2 segments) is zipped to the n_edge-segment edges.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

MAX_FACTOR = 64.0
PHONG_SHAPE = 0.75  # Boubekeur & Alexa's alpha: 0 is flat, 1 the full projection
PARTITIONING = ("INTEGER", "FRACTIONAL_ODD", "FRACTIONAL_EVEN", "POW2")
SURFACES = ("FLAT", "PHONG", "PN")
CORNER, EDGE, INTERIOR = 0, 1, 2


def segment_count(factor: float, partitioning: str) -> int:
    """Segments per edge for a factor under a partitioning mode (Direct3D 11's rounding)."""
    f = float(np.clip(factor if math.isfinite(factor) else 1.0, 1.0, MAX_FACTOR))
    if partitioning == "INTEGER":
        return int(math.ceil(f - 1e-9))
    if partitioning == "POW2":
        return 1 << int(math.ceil(math.log2(f) - 1e-9))
    if partitioning == "FRACTIONAL_ODD":
        n = int(math.ceil(f - 1e-9))
        return min(n if n % 2 == 1 else n + 1, 63)
    if partitioning == "FRACTIONAL_EVEN":
        n = int(math.ceil(max(f, 2.0) - 1e-9))
        return n if n % 2 == 0 else n + 1
    raise ValueError(f"unknown partitioning '{partitioning}'")


def edge_parameters(factor: float, partitioning: str) -> np.ndarray:
    """Monotonic, exactly symmetric points 0 = t0 < ... < tn = 1 along an edge."""
    n = segment_count(factor, partitioning)
    if partitioning in ("INTEGER", "POW2") or n == 1:
        return np.linspace(0.0, 1.0, n + 1)
    low = 1.0 if partitioning == "FRACTIONAL_ODD" else 2.0
    f = float(np.clip(factor, low, MAX_FACTOR))
    full = 1.0 / f
    small = max((1.0 - (n - 2) * full) / 2.0, 0.0)  # 0 when f falls to the next lower count
    side = (n - 2) // 2
    if n % 2 == 1:  # odd: full ... full, small, full (centre), small, full ... full
        lengths = [full] * side + [small, full, small] + [full] * side
    else:  # even: full ... full, small, small, full ... full
        lengths = [full] * side + [small, small] + [full] * side
    t = np.concatenate([[0.0], np.cumsum(lengths)])
    t /= t[-1]
    return (t + (1.0 - t[::-1])) / 2.0


@dataclass(frozen=True)
class Template:
    """One triangle's subdivision: barycentric points (weights of corners 0, 1, 2), triangles
    over them (counter-clockwise like the input), and where each point comes from:
    (CORNER, c, 0), (EDGE, e, k) the k-th inner point of local edge e (0: corners 0-1,
    1: 1-2, 2: 2-0) counted from its first corner, or (INTERIOR, 0, 0)."""

    bary: np.ndarray
    triangles: np.ndarray
    source: np.ndarray
    edge_segments: int

    @property
    def interior_points(self) -> np.ndarray:
        return np.flatnonzero(self.source[:, 0] == INTERIOR)


def _grid(n: int, warp=lambda u: u):
    """Regular grid (i, j, k), i + j + k = n: points, their integer coordinates, n^2 triangles."""
    coords = [(i, j, n - i - j) for i in range(n, -1, -1) for j in range(n - i, -1, -1)]
    index = {c: p for p, c in enumerate(coords)}
    raw = warp(np.array(coords, dtype=np.float64) / n)
    bary = raw / raw.sum(axis=1, keepdims=True)
    triangles = []
    for i in range(n):
        for j in range(n - i):
            k = n - 1 - i - j
            triangles.append((index[(i + 1, j, k)], index[(i, j + 1, k)], index[(i, j, k + 1)]))
            if k >= 1:  # the downward triangle between three upward ones
                triangles.append((index[(i + 1, j + 1, k - 1)], index[(i, j + 1, k)], index[(i + 1, j, k)]))
    return bary, coords, triangles


def _regular(n: int, params: np.ndarray) -> Template:
    bary, coords, triangles = _grid(n, lambda u: np.interp(u, np.linspace(0.0, 1.0, n + 1), params))
    sources = []
    for i, j, k in coords:
        if n in (i, j, k):
            sources.append((CORNER, (i, j, k).index(n), 0))
        elif k == 0:
            sources.append((EDGE, 0, j - 1))
        elif i == 0:
            sources.append((EDGE, 1, k - 1))
        elif j == 0:
            sources.append((EDGE, 2, i - 1))
        else:
            sources.append((INTERIOR, 0, 0))
    return Template(bary, np.array(triangles, np.int64).reshape(-1, 3), np.array(sources, np.int64), n)


def _ringed(n_edge: int, edge_params: np.ndarray, n_inside: int) -> Template:
    """The inside grid, shrunk by one ring, zipped to edges of a different segment count."""
    corners = np.eye(3)
    bary, sources, triangles = [], [], []

    def add(point, source) -> int:
        bary.append(point)
        sources.append(source)
        return len(bary) - 1

    corner_ids = [add(corners[c], (CORNER, c, 0)) for c in range(3)]
    outer = []  # per edge: point ids from its first corner to its second
    for e in range(3):
        a, b = corners[e], corners[(e + 1) % 3]
        inner_ids = [add((1 - t) * a + t * b, (EDGE, e, k)) for k, t in enumerate(edge_params[1:-1])]
        outer.append([corner_ids[e], *inner_ids, corner_ids[(e + 1) % 3]])
    inner_n = n_inside - 2
    # the inner triangle spans (n_inside - 2) / n_inside of the whole: its segments keep the inside spacing
    ring = 2.0 / (3.0 * max(n_inside, 3))
    if inner_n >= 1:
        grid_bary, coords, grid_triangles = _grid(inner_n)
        shrunk = ring + (1.0 - 3.0 * ring) * grid_bary
        grid_ids = [add(p, (INTERIOR, 0, 0)) for p in shrunk]
        triangles += [tuple(grid_ids[v] for v in t) for t in grid_triangles]
        lookup = {c: grid_ids[p] for p, c in enumerate(coords)}
        inner = []
        for e in range(3):  # the inner triangle's edge e runs from its corner e to corner e + 1
            start, end = [0, 0, 0], [0, 0, 0]
            start[e], end[(e + 1) % 3] = inner_n, inner_n
            steps = [tuple(start[d] + (end[d] - start[d]) * s // inner_n for d in range(3)) for s in range(inner_n + 1)]
            inner.append([lookup[c] for c in steps])
    else:
        centre = add(np.full(3, 1.0 / 3.0), (INTERIOR, 0, 0))
        inner = [[centre] for _ in range(3)]
    for e in range(3):
        triangles += _zip(outer[e], inner[e])
    return Template(np.array(bary), np.array(triangles, np.int64).reshape(-1, 3), np.array(sources, np.int64), n_edge)


def _zip(outer: list[int], inner: list[int]) -> list[tuple[int, int, int]]:
    """Triangulate the strip between an outer polyline and the inner one beside it (on its left)."""
    a, b = len(outer) - 1, len(inner) - 1
    i = j = 0
    triangles = []
    while i < a or j < b:
        advance_outer = j == b or (i < a and (i + 1) / a <= (j + 1) / b)
        if advance_outer:
            triangles.append((outer[i], outer[i + 1], inner[j]))
            i += 1
        else:
            triangles.append((outer[i], inner[j + 1], inner[j]))
            j += 1
    return triangles


@lru_cache(maxsize=64)
def template(edge_factor: float, inside_factor: float, partitioning: str) -> Template:
    n_edge = segment_count(edge_factor, partitioning)
    n_inside = segment_count(inside_factor, partitioning)
    edge_params = edge_parameters(edge_factor, partitioning)
    if n_edge == n_inside:
        return _regular(n_edge, edge_params)
    return _ringed(n_edge, edge_params, n_inside)


def triangles_per_input(edge_factor: float, inside_factor: float, partitioning: str) -> int:
    """The documented count: n^2 for equal counts; else (n_in - 2)^2 + 3 (n_edge + n_in - 2) for
    n_in >= 3, and 3 n_edge (a fan to the centre) below."""
    n_edge = segment_count(edge_factor, partitioning)
    n_inside = segment_count(inside_factor, partitioning)
    if n_edge == n_inside:
        return n_edge * n_edge
    if n_inside >= 3:
        return (n_inside - 2) ** 2 + 3 * (n_edge + n_inside - 2)
    return 3 * n_edge


@dataclass
class Tessellated:
    positions: np.ndarray  # (triangles x points, 3) float32
    normals: np.ndarray
    uvs: np.ndarray
    triangles: np.ndarray  # (n, 3) int32 indices into the arrays above, grouped by material
    material_ranges: list  # (material index, first triangle, end) of each group


def unit_vectors(v: np.ndarray) -> np.ndarray:
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    return np.where(length > 1e-20, v / np.maximum(length, 1e-30), 0.0)


def _pn_basis(bary: np.ndarray) -> np.ndarray:
    """(m, 10) cubic Bernstein weights of a PN triangle's control points, in _pn_controls order."""
    u, v, w = bary[:, 0], bary[:, 1], bary[:, 2]
    return np.stack([u**3, v**3, w**3, 3 * u * u * v, 3 * u * v * v, 3 * u * u * w, 3 * v * v * w,
                     3 * u * w * w, 3 * v * w * w, 6 * u * v * w], axis=1)


def _pn_controls(p, n):
    """(t, 10, 3) control points of PN triangles (Vlachos et al.) from positions and normals."""
    p1, p2, p3 = p[:, 0], p[:, 1], p[:, 2]
    n1, n2, n3 = n[:, 0], n[:, 1], n[:, 2]

    def control(pa, pb, na):
        w = np.sum((pb - pa) * na, axis=-1, keepdims=True)
        return (2.0 * pa + pb - w * na) / 3.0

    b210, b120 = control(p1, p2, n1), control(p2, p1, n2)
    b021, b012 = control(p2, p3, n2), control(p3, p2, n3)
    b102, b201 = control(p3, p1, n3), control(p1, p3, n1)
    e = (b210 + b120 + b021 + b012 + b102 + b201) / 6.0
    b111 = e + (e - (p1 + p2 + p3) / 3.0) / 2.0
    return np.stack([p1, p2, p3, b210, b120, b201, b021, b102, b012, b111], axis=1)


def _surface_points(bary, p, n, surface):
    """Positions at barycentric `bary` (m, 3) on triangles with corner positions p and geometry
    normals n, both (t, 3, 3): (t, m, 3). Batched matrix products, no per-point Python."""
    flat = bary @ p  # (m, 3) @ (t, 3, 3) -> (t, m, 3)
    if surface == "FLAT":
        return flat
    if surface == "PHONG":
        # p* = sum_k b_k (p - ((p - P_k) . N_k) N_k) = p - sum_k b_k ((p - P_k) . N_k) N_k
        heights = flat @ n.transpose(0, 2, 1) - np.sum(p * n, axis=-1)[:, None, :]  # (t, m, 3 corners)
        phong = flat - (heights * bary[None]) @ n
        return (1.0 - PHONG_SHAPE) * flat + PHONG_SHAPE * phong
    return _pn_basis(bary) @ _pn_controls(p, n)


def _pn_normals(bary, p, n):
    """PN triangles' quadratic normal field at `bary` (corner normals n)."""
    p1, p2, p3 = p[:, 0], p[:, 1], p[:, 2]
    n1, n2, n3 = n[:, 0], n[:, 1], n[:, 2]

    def mid(pa, pb, na, nb):
        d = pb - pa
        length2 = np.sum(d * d, axis=-1, keepdims=True)
        v = np.where(length2 > 1e-30, 2.0 * np.sum(d * (na + nb), axis=-1, keepdims=True) / np.maximum(length2, 1e-30), 0.0)
        return unit_vectors(na + nb - v * d)

    n110, n011, n101 = mid(p1, p2, n1, n2), mid(p2, p3, n2, n3), mid(p3, p1, n3, n1)
    u, v, w = bary[:, 0], bary[:, 1], bary[:, 2]
    basis = np.stack([u * u, v * v, w * w, u * v, v * w, u * w], axis=1)  # (m, 6)
    return unit_vectors(basis @ np.stack([n1, n2, n3, n110, n011, n101], axis=1))


CHUNK_POINTS = 2_000_000  # output points per numpy batch: bounds the temporary memory


def tessellate(arrays, edge_factor: float, inside_factor: float, partitioning: str, surface: str) -> Tessellated:
    """Subdivide every triangle of `arrays` (mesh_cache.MeshArrays), in chunks of triangles."""
    tpl = template(float(edge_factor), float(inside_factor), partitioning)
    if not arrays.triangles_by_material:
        empty = np.zeros((0, 3), np.float32)
        return Tessellated(empty, empty, np.zeros((0, 2), np.float32), np.zeros((0, 3), np.int32), [])
    tri_corners = np.concatenate(list(arrays.triangles_by_material.values()))
    per_input = len(tpl.triangles)
    ranges, start = [], 0
    for material, tris in arrays.triangles_by_material.items():
        ranges.append((material, start * per_input, (start + len(tris)) * per_input))
        start += len(tris)
    step = max(1, CHUNK_POINTS // len(tpl.bary))
    parts = [_tessellate_chunk(arrays, tri_corners[i:i + step], tpl, surface) for i in range(0, len(tri_corners), step)]
    m_count = len(tpl.bary)
    offsets = (np.arange(len(tri_corners), dtype=np.int32) * m_count)[:, None, None]
    return Tessellated(
        positions=np.concatenate([q[0] for q in parts]),
        normals=np.concatenate([q[1] for q in parts]),
        uvs=np.concatenate([q[2] for q in parts]),
        triangles=(tpl.triangles.astype(np.int32)[None] + offsets).reshape(-1, 3),
        material_ranges=ranges,
    )


def _tessellate_chunk(arrays, tri_corners: np.ndarray, tpl: Template, surface: str):
    corner_vertices = arrays.corner_vertices
    t_count, m_count = len(tri_corners), len(tpl.bary)
    bary = tpl.bary.astype(np.float32)
    p = arrays.corner_positions[tri_corners]  # (t, 3, 3) float32
    shape_normals = None if surface == "FLAT" else arrays.smooth_corner_normals()[tri_corners]
    corner_normals = arrays.corner_normals[tri_corners]
    uv = arrays.corner_uvs[tri_corners]

    positions = np.empty((t_count, m_count, 3), np.float32)
    corner_points = tpl.source[:, 0] == CORNER
    positions[:, corner_points] = p[:, tpl.source[corner_points, 1]]
    interior = tpl.interior_points
    if len(interior):
        positions[:, interior] = _surface_points(bary[interior], p, shape_normals, surface)
    _edge_points(positions, tpl, p, shape_normals, tri_corners, corner_vertices, surface)

    normals = _pn_normals(bary, p, unit_vectors(corner_normals)) if surface == "PN" else bary @ corner_normals
    uvs = bary @ uv
    # zero-area input gives no NaN here (every division is guarded); none may reach the GPU anyway
    return tuple(_finite(a.reshape(-1, a.shape[-1])) for a in (positions, normals, uvs))


def _finite(a: np.ndarray) -> np.ndarray:
    """a with NaN/Inf replaced; one cheap pass (a sum) when, as always expected, there are none."""
    return a if np.isfinite(a.sum(dtype=np.float64)) else np.nan_to_num(a, copy=False)


def _edge_points(positions, tpl: Template, p, shape_normals, tri_corners, corner_vertices, surface) -> None:
    """Fill the edge points of every triangle from a per-mesh-edge evaluation in canonical order
    (from the lower vertex index), so both triangles of an edge get identical bits."""
    inner = tpl.edge_segments - 1
    if inner <= 0:
        return
    t_count = len(tri_corners)
    vertex = corner_vertices[tri_corners]  # (t, 3) mesh vertex of each corner
    local_edges = np.array([(0, 1), (1, 2), (2, 0)])
    params = tpl.bary[np.flatnonzero((tpl.source[:, 0] == EDGE) & (tpl.source[:, 1] == 0))]
    params = params[np.argsort(tpl.source[(tpl.source[:, 0] == EDGE) & (tpl.source[:, 1] == 0), 2])][:, 1]
    for e, (a, b) in enumerate(local_edges):
        va, vb = vertex[:, a], vertex[:, b]
        forward = va <= vb  # canonical: from the lower vertex index
        start = np.where(forward[:, None], a, b)
        end = np.where(forward[:, None], b, a)
        rows = np.arange(t_count)[:, None]
        two = np.stack([start[:, 0], end[:, 0]], axis=1)  # (t, 2) local corners, canonical order
        pe = p[rows, two]  # (t, 2, 3)
        ne = pe if shape_normals is None else shape_normals[rows, two]  # FLAT reads no normals
        # evaluate as a degenerate triangle (third weight 0): the third corner cannot change bits
        bary = np.zeros((inner, 3), np.float32)
        bary[:, 0], bary[:, 1] = 1.0 - params, params
        tri = np.concatenate([pe, pe[:, :1]], axis=1)
        tri_n = np.concatenate([ne, ne[:, :1]], axis=1)
        values = _surface_points(bary, tri, tri_n, surface)  # (t, inner, 3), canonical order
        ids = np.flatnonzero((tpl.source[:, 0] == EDGE) & (tpl.source[:, 1] == e))
        ks = tpl.source[ids, 2]
        # k-th point from the local first corner: values[k] forward, values[inner - 1 - k] backward
        positions[:, ids] = np.where(forward[:, None, None], values, values[:, ::-1])[:, ks]


def cubic_bernstein(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(m,) parameters -> (m, 4) cubic Bernstein weights and their derivatives, in float64."""
    t = np.asarray(t, np.float64)[:, None]
    s = 1.0 - t
    weights = np.concatenate([s**3, 3.0 * t * s * s, 3.0 * t * t * s, t**3], axis=1)
    slopes = np.concatenate([-3.0 * s * s, 3.0 * s * s - 6.0 * t * s, 6.0 * t * s - 3.0 * t * t, 3.0 * t * t], axis=1)
    return weights, slopes


def bicubic_patches(control: np.ndarray, params: np.ndarray):
    """Bicubic Bezier patches `control` (P, 4 rows, 4 columns, 3) on the grid params x params:
    positions and the derivatives along rows (u) and columns (v), each (P, m, m, 3)."""
    weights, slopes = cubic_bernstein(params)
    positions = np.einsum("ui,pijc,vj->puvc", weights, control, weights)
    along_u = np.einsum("ui,pijc,vj->puvc", slopes, control, weights)
    along_v = np.einsum("ui,pijc,vj->puvc", weights, control, slopes)
    return positions, along_u, along_v
