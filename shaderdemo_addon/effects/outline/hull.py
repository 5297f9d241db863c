"""The outline hull's mesh data: per-corner attributes that push the inverted hull out by the width
asked with no gaps (hull_attributes), and the batches that draw them (hull_batches), derived once
per mesh and kept in its cache entry's `derived` (a changed mesh is a new entry)."""

from __future__ import annotations

import gpu
import numpy as np

from ...draw.mesh_buffers import mesh_buffers
from ...scene.mesh_cache import CacheEntry, MeshCache
from ...scene.welding import group_sums

HULL_PUSH_CAP = 4.0  # most widths a hull corner moves: faces at 75.5 degrees or more to its push fold back
HULL_FACE_SLOTS = 3  # distinct normals a hull corner carries for the screen-space mitre


def hull_attributes(group: np.ndarray, unit: np.ndarray) -> dict[str, np.ndarray]:
    """Per corner, what effects/outline/outline_vert.glsl needs to push an inverted hull out by the width
    asked on every silhouette edge, with no gaps (every corner at a position gets the same):

    - `hull` (xyz, w): the average of the *distinct* normals at the position (each once: averaging
      every corner leans towards the side with more corners, as at a cylinder's rim: the smoothed
      outline normal) and 1 / the smallest cosine between it and them (capped at HULL_PUSH_CAP), so
      pushing by that many widths offsets every face there by one width: the push off the
      silhouette.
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
    direction, cancelled = group_sums(owner, normal, groups)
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



DERIVED_KEY = "outline_hull"  # this effect's place in CacheEntry.derived
BYTES_KEY = "outline_hull_bytes"  # the size of its hull buffer (the stats' outline_hull_bytes)
HULL_INPUTS = ("hull", "hull_a", "hull_b", "hull_c")  # each 4 snorm int16 (outline_vert.glsl: HULL_PUSH_CAP)


def compact_hull(attributes: dict[str, np.ndarray]) -> dict[str, np.ndarray]:
    """hull_attributes as 4 snorm int16 each, 32 bytes a corner instead of 56 float32 (the largest
    item of a 1 M-triangle scene's memory): unit vectors to 3e-5, the push over HULL_PUSH_CAP and the
    count over HULL_FACE_SLOTS + 1, both decoded exactly (outline_vert.glsl)."""
    out = {}
    for name in HULL_INPUTS:
        values = np.zeros((len(attributes[name]), 4), np.float64)
        values[:, :attributes[name].shape[1]] = attributes[name]
        out[name] = values
    out["hull"][:, 3] /= HULL_PUSH_CAP
    out["hull_a"][:, 3] /= HULL_FACE_SLOTS + 1
    return {name: np.round(np.clip(v, -1.0, 1.0) * 32767.0).astype(np.int16) for name, v in out.items()}


def snorm_buffer(attributes: dict[str, np.ndarray]) -> gpu.types.GPUVertBuf:
    """A vertex buffer of (n, k) int16 arrays, each read by the shader as floats in -1..1."""
    fmt = gpu.types.GPUVertFormat()
    for name, values in attributes.items():
        fmt.attr_add(id=name, comp_type="I16", len=values.shape[1], fetch_mode="INT_TO_FLOAT_UNIT")
    vbo = gpu.types.GPUVertBuf(fmt, len(next(iter(attributes.values()))))
    for name, values in attributes.items():
        vbo.attr_fill(name, np.ascontiguousarray(values))
    return vbo


def hull_batches(meshes: MeshCache, entry: CacheEntry, name: str) -> dict[int, gpu.types.GPUBatch]:
    """Per material: the mesh's own vertex and index buffers (draw/mesh_buffers.py) plus one buffer
    of hull_attributes (compact_hull), made when the entry is first outlined."""
    batches = entry.derived.get(DERIVED_KEY)
    if batches is None:
        buffers = mesh_buffers(meshes, entry, name)
        attributes = compact_hull(hull_attributes(*entry.arrays.welded()))
        hull = snorm_buffer(attributes)
        entry.derived[BYTES_KEY] = sum(a.nbytes for a in attributes.values())
        entry.arrays.forget_welding()  # uploaded: not kept resident (benchmarks/bench_frame_overhead.py)
        batches = {}
        for material, ibo in buffers.index_buffers.items():
            batch = gpu.types.GPUBatch(type="TRIS", buf=buffers.vertex_buffer, elem=ibo)
            batch.vertbuf_add(hull)
            batches[material] = batch
        entry.derived[DERIVED_KEY] = batches
    return batches
