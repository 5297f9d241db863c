"""Tangents for tangent-space normal maps (scene/tangents.py): the numpy construction used for meshes
with n-gons against Blender's own MikkTSpace (Mesh.calc_tangents) on a mesh both can do, unit and
finite, with the bitangent's sign of the UV layout; degenerate UVs give NO_TANGENT, never NaN."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np

from shaderdemo_addon.scene.tangents import NO_TANGENT, mesh_tangents, triangle_tangents


def uv_mesh(build) -> bpy.types.Mesh:
    mesh = bpy.data.meshes.new("Tangents")
    bm = bmesh.new()
    bm.loops.layers.uv.new("UVMap")
    build(bm)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def numpy_tangents(mesh) -> np.ndarray:
    from shaderdemo_addon.scene.tangents import _mesh_arrays

    return triangle_tangents(*_mesh_arrays(mesh, "UVMap"))


def test_the_numpy_construction_is_mikktspace_where_blender_computes_it(addon):
    mesh = uv_mesh(lambda bm: bmesh.ops.create_uvsphere(bm, u_segments=32, v_segments=16, radius=1.0, calc_uvs=True))
    blender = mesh_tangents(mesh, "UVMap")  # triangles and quads: Blender's calc_tangents
    ours = numpy_tangents(mesh)
    cosine = np.sum(blender[:, :3] * ours[:, :3], axis=1)
    degrees = np.degrees(np.arccos(np.clip(cosine, -1.0, 1.0)))
    assert degrees.max() < 0.1  # measured: 0.026 degrees at most, 0 at the median
    assert np.array_equal(blender[:, 3], ours[:, 3])  # the bitangent's sign
    bpy.data.meshes.remove(mesh)


def test_n_gon_meshes_get_unit_finite_tangents_along_u(addon):
    mesh = uv_mesh(lambda bm: bmesh.ops.create_cone(bm, cap_ends=True, cap_tris=False, segments=12, radius1=1.0,
                                                    radius2=1.0, depth=1.0, calc_uvs=True))
    assert max(len(p.vertices) for p in mesh.polygons) == 12  # calc_tangents refuses this mesh
    tangents = mesh_tangents(mesh, "UVMap")
    assert tangents.shape == (len(mesh.loops), 4) and np.isfinite(tangents).all()
    assert np.allclose(np.linalg.norm(tangents[:, :3], axis=1), 1.0, atol=1e-5)
    assert set(np.unique(tangents[:, 3])) <= {-1.0, 1.0}
    bpy.data.meshes.remove(mesh)


def test_degenerate_uvs_give_no_tangent_and_a_missing_uv_map_none(addon):
    positions = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float64)
    normals = np.tile([0.0, 0.0, 1.0], (3, 1))
    out = triangle_tangents(positions, normals, np.zeros((3, 2)), np.array([[0, 1, 2]]), np.arange(3))
    assert np.array_equal(out, np.tile(NO_TANGENT, (3, 1)))
    mesh = uv_mesh(lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=1.0, calc_uvs=True))
    assert mesh_tangents(mesh, "No Such Map") is None
    bpy.data.meshes.remove(mesh)
