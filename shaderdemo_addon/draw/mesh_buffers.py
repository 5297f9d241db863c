"""GPU buffers of a cached mesh: one vertex buffer, one batch per material and, made on first use,
an edge batch (wireframe). Made from a scene/mesh_cache.py CacheEntry when it is first drawn and kept
in the entry's `buffers` slot, so they live as long as the entry (a re-extracted mesh is a new
entry, with none)."""

from __future__ import annotations

from dataclasses import dataclass, field

import gpu
import numpy as np

from ..scene.mesh_cache import CacheEntry, MeshCache
from ..scene.mesh_read import MeshArrays


def vertex_buffer(attributes: dict[str, np.ndarray]) -> gpu.types.GPUVertBuf:
    """One float32 vertex buffer holding each (name -> (n, k) array) as an attribute of k components."""
    fmt = gpu.types.GPUVertFormat()
    for name, values in attributes.items():
        fmt.attr_add(id=name, comp_type="F32", len=values.shape[1], fetch_mode="FLOAT")
    count = len(next(iter(attributes.values())))
    vbo = gpu.types.GPUVertBuf(fmt, count)
    for name, values in attributes.items():
        vbo.attr_fill(name, np.ascontiguousarray(values, dtype=np.float32))
    return vbo


@dataclass
class MeshBuffers:
    """One vertex buffer (pos, nor, uv per corner), its index buffer and batch per material, and
    the edge batch once the wireframe asks for it. Effects that draw the mesh with more attributes
    share the vertex and index buffers (effects/outline/hull.py)."""

    triangle_batches: dict[int, gpu.types.GPUBatch] = field(default_factory=dict)
    vertex_buffer: gpu.types.GPUVertBuf | None = None
    index_buffers: dict[int, gpu.types.GPUIndexBuf] = field(default_factory=dict)
    _edge_batch: gpu.types.GPUBatch | None = None
    _material_batches: dict = field(default_factory=dict)  # (material, colour, tangents) -> batch

    def material_batch(self, arrays: MeshArrays, material: int, color: str | None = None,
                       tangents: str | None = None) -> gpu.types.GPUBatch | None:
        """The material's triangles with, in a second vertex buffer, the colour attribute `color` ('' = the
        mesh's default) as `col` and the tangents of the UV map `tangents` ('' = the render one) as `tan`,
        those the mesh has (scene/mesh_read.py); None when it has neither."""
        if material not in self.index_buffers:
            return None
        color = None if color is None else (color or arrays.default_color)
        extra = {}
        if color is not None and color in arrays.corner_colors:
            extra["col"] = arrays.corner_colors[color]
        if tangents is not None and arrays.corner_tangents.get(tangents) is not None:
            extra["tan"] = arrays.corner_tangents[tangents]
        if not extra:
            return None
        key = (material, color if "col" in extra else None, tangents if "tan" in extra else None)
        if key not in self._material_batches:
            batch = gpu.types.GPUBatch(type="TRIS", buf=self.vertex_buffer, elem=self.index_buffers[material])
            batch.vertbuf_add(vertex_buffer(extra))
            self._material_batches[key] = batch
        return self._material_batches[key]

    @property
    def edges_uploaded(self) -> bool:
        return self._edge_batch is not None

    def edge_batch(self, arrays: MeshArrays) -> gpu.types.GPUBatch | None:
        """Lines over the mesh's vertices (None without edges); uploaded when first drawn."""
        if self._edge_batch is None and arrays.edge_count:
            vbo = vertex_buffer({"pos": arrays.vertex_positions})
            ibo = gpu.types.GPUIndexBuf(type="LINES", seq=arrays.edges)
            self._edge_batch = gpu.types.GPUBatch(type="LINES", buf=vbo, elem=ibo)
        return self._edge_batch


def upload_mesh(arrays: MeshArrays) -> MeshBuffers:
    result = MeshBuffers()
    if arrays.triangle_count:
        vbo = vertex_buffer({"pos": arrays.corner_positions, "nor": arrays.corner_normals, "uv": arrays.corner_uvs})
        result.vertex_buffer = vbo
        for material, tris in arrays.triangles_by_material.items():
            ibo = gpu.types.GPUIndexBuf(type="TRIS", seq=tris)
            result.index_buffers[material] = ibo
            result.triangle_batches[material] = gpu.types.GPUBatch(type="TRIS", buf=vbo, elem=ibo)
    return result


def mesh_buffers(meshes: MeshCache, entry: CacheEntry, name: str) -> MeshBuffers:
    """The entry's buffers, uploaded when it is first drawn (and named in the cache's
    `uploaded_this_frame`, the frame's stats)."""
    if entry.buffers is None:
        entry.buffers = upload_mesh(entry.arrays)
        meshes.uploaded_this_frame.append(name)
    return entry.buffers
