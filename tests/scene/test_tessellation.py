"""CPU tessellation: documented counts, watertight output, exact interpolation, curved error, budget."""

from __future__ import annotations

import itertools

import bmesh
import bpy
import numpy as np
import pytest
from helpers.scenes import mesh_object, ortho_camera, sun

from shaderdemo_addon.scene import tessellation
from shaderdemo_addon.scene.mesh_read import extract_mesh

FACTORS = (1.0, 2.0, 3.0, 4.0, 4.5, 7.3, 16.0)


def icosphere_arrays(subdivisions=1, smooth=True):
    mesh = bpy.data.meshes.new("TessIco")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=1.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth() if smooth else mesh.shade_flat()
    arrays = extract_mesh(mesh)
    bpy.data.meshes.remove(mesh)
    return arrays


@pytest.mark.parametrize("partitioning", tessellation.PARTITIONING)
def test_counts_match_the_documented_formulas(partitioning):
    for edge, inside in itertools.product(FACTORS, FACTORS):
        tpl = tessellation.template(edge, inside, partitioning)
        n_edge = tessellation.segment_count(edge, partitioning)
        n_inside = tessellation.segment_count(inside, partitioning)
        assert len(tpl.triangles) == tessellation.triangles_per_input(edge, inside, partitioning)
        if n_edge == n_inside:
            assert len(tpl.triangles) == n_edge**2 and len(tpl.bary) == (n_edge + 1) * (n_edge + 2) // 2
        assert np.sum(tpl.source[:, 0] == tessellation.EDGE) == 3 * (n_edge - 1)
        # a valid triangulation of the triangle: every triangle counter-clockwise, areas sum to the whole
        b = tpl.bary[:, 1:]
        t = tpl.triangles
        u, v = b[t[:, 1]] - b[t[:, 0]], b[t[:, 2]] - b[t[:, 0]]
        cross = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]  # 2-D cross (np.cross of 2-vectors is deprecated in numpy 2)
        assert cross.min() > 0 and cross.sum() / 2 == pytest.approx(0.5, abs=1e-12)
    assert tessellation.segment_count(4.0, "INTEGER") == 4 and tessellation.segment_count(4.2, "INTEGER") == 5
    assert tessellation.segment_count(5.0, "POW2") == 8 and tessellation.segment_count(4.0, "FRACTIONAL_ODD") == 5
    assert tessellation.segment_count(3.0, "FRACTIONAL_EVEN") == 4


def test_fractional_partitioning_moves_vertices_continuously():
    for partitioning in ("FRACTIONAL_ODD", "FRACTIONAL_EVEN"):
        previous = None
        for factor in np.linspace(3.01, 6.99, 200):
            params = tessellation.edge_parameters(factor, partitioning)
            assert np.all(np.diff(params) >= 0) and params[0] == 0 and params[-1] == 1
            assert np.allclose(params, 1 - params[::-1], atol=1e-15)  # symmetric
            if previous is not None and len(previous) == len(params):
                assert np.abs(params - previous).max() < 0.02  # small factor step, small move
            previous = params


@pytest.mark.parametrize("surface", tessellation.SURFACES)
@pytest.mark.parametrize("smooth", [True, False])
def test_closed_input_stays_watertight_without_duplicate_edge_vertices(surface, smooth):
    arrays = icosphere_arrays(1, smooth)
    for edge, inside, partitioning in ((4.0, 4.0, "INTEGER"), (3.0, 6.0, "INTEGER"), (5.5, 2.5, "FRACTIONAL_ODD")):
        out = tessellation.tessellate(arrays, edge, inside, partitioning, surface)
        welded, ids = np.unique(out.positions, axis=0, return_inverse=True)  # exact (bitwise) welding
        ids = ids.reshape(-1)
        tris = ids[out.triangles]
        assert np.all(tris[:, 0] != tris[:, 1]) and np.all(tris[:, 1] != tris[:, 2])
        edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
        _, counts = np.unique(edges, axis=0, return_counts=True)
        assert np.all(counts == 2), f"{surface} {edge}/{inside}: open edges"
        near = np.unique(np.round(welded / 1e-6).astype(np.int64), axis=0)
        assert len(near) == len(welded)  # no vertices a rounding error apart: shared edges share vertices
        # Euler characteristic of a closed sphere: V - E + F = 2
        assert len(welded) - len(np.unique(edges, axis=0)) + len(tris) == 2


def test_flat_interpolation_matches_numpy_reference():
    arrays = icosphere_arrays(1, smooth=True)
    edge, inside = 5.0, 5.0
    out = tessellation.tessellate(arrays, edge, inside, "INTEGER", "FLAT")
    tpl = tessellation.template(edge, inside, "INTEGER")
    corners = np.concatenate(list(arrays.triangles_by_material.values()))
    for name, source, got in (("positions", arrays.corner_positions, out.positions),
                              ("normals", arrays.corner_normals, out.normals), ("uvs", arrays.corner_uvs, out.uvs)):
        expected = np.einsum("mk,tkc->tmc", tpl.bary, source[corners].astype(np.float64)).reshape(-1, source.shape[1])
        assert np.abs(got - expected).max() < 2e-6, name


def test_degenerate_input_triangles_give_no_nan():
    mesh = bpy.data.meshes.new("Degenerate")
    mesh.from_pydata([(0, 0, 0), (1, 0, 0), (2, 0, 0), (0, 0, 0), (0, 1, 0)], [],
                     [(0, 1, 2), (0, 3, 4), (0, 1, 4)])  # collinear, coincident corners, one good
    arrays = extract_mesh(mesh)
    bpy.data.meshes.remove(mesh)
    for surface, partitioning in itertools.product(tessellation.SURFACES, tessellation.PARTITIONING):
        out = tessellation.tessellate(arrays, 6.0, 3.0, partitioning, surface)
        assert out.material_ranges[-1][2] == len(out.triangles)
        assert all(np.isfinite(a).all() for a in (out.positions, out.normals, out.uvs))


@pytest.mark.parametrize("surface", ["PHONG", "PN"])
def test_sphere_error_falls_with_the_factor(surface):
    arrays = icosphere_arrays(1, smooth=True)
    errors = []
    for factor in (1.0, 2.0, 4.0, 8.0, 16.0):
        out = tessellation.tessellate(arrays, factor, factor, "INTEGER", surface)
        centroids = out.positions[out.triangles].mean(axis=1)
        points = np.concatenate([out.positions, centroids])
        errors.append(float(np.abs(np.linalg.norm(points, axis=1) - 1.0).max()))
    # monotone (it flattens out at the curved surface's own distance from the sphere)
    assert all(later <= earlier + 1e-6 for earlier, later in zip(errors, errors[1:])), errors
    assert errors[-1] < 0.35 * errors[0], errors
    flat = tessellation.tessellate(arrays, 16.0, 16.0, "INTEGER", "FLAT")
    flat_error = np.abs(np.linalg.norm(flat.positions[flat.triangles].mean(axis=1), axis=1) - 1).max()
    assert errors[-1] < 0.5 * flat_error  # curved modes actually round the sphere


def tessellated_object(scene, factor=4.0, surface="FLAT"):
    ob = mesh_object(scene, "TessIco", lambda bm: bmesh.ops.create_icosphere(bm, subdivisions=1, radius=1.0))
    settings = ob.shaderdemo
    settings.tessellation.enabled = True
    settings.tessellation.edge_factor = settings.tessellation.inside_factor = factor
    settings.tessellation.surface = surface
    return ob


def test_tessellation_is_cached_and_recomputed_per_object(addon, scene):
    ortho_camera(scene, 2.6)
    a = tessellated_object(scene, 4.0)
    b = tessellated_object(scene, 2.0)
    b.location.x = 1.5
    sun(scene, "Key", (1, 1, 1), (0.3, 0.2, 1.0))
    addon.render_image(scene, 48, 48)
    stats = addon.last_frame_stats()
    assert sorted(stats["tessellated"]) == sorted([a.name, b.name]) and stats["triangles"] == 20 * 16 + 20 * 4
    addon.render_image(scene, 48, 48)
    stats = addon.last_frame_stats()
    assert stats["tessellated"] == [] and stats["uploaded"] == [] and stats["extracted"] == []
    a.shaderdemo.tessellation.edge_factor = a.shaderdemo.tessellation.inside_factor = 8.0
    addon.render_image(scene, 48, 48)
    stats = addon.last_frame_stats()
    assert stats["tessellated"] == [a.name] and stats["uploaded"] == [a.name] and stats["triangles"] == 20 * 64 + 80


def test_budget_clamps_with_a_visible_warning(addon, scene):
    ortho_camera(scene, 2.6)
    tessellated_object(scene, 64.0)
    scene.shaderdemo.tessellation.triangle_budget = 5000
    image = addon.render_image(scene, 32, 32)
    stats = addon.last_frame_stats()
    assert stats["triangles"] <= 5000 and stats["triangles"] >= 20
    assert any("budget" in w for w in stats["warnings"]) and np.isfinite(image).all()


def test_curved_surface_rounds_the_silhouette_and_wireframe_shows_new_edges(addon, scene):
    ortho_camera(scene, 2.4)
    ob = tessellated_object(scene, 1.0, "PN")
    flat = addon.render_image(scene, 96, 96)
    ob.shaderdemo.tessellation.edge_factor = ob.shaderdemo.tessellation.inside_factor = 8.0
    curved = addon.render_image(scene, 96, 96)
    covered = lambda img: np.any(np.abs(img[..., :3] - (0.1, 0.2, 0.3)) > 1e-3, axis=-1).sum()  # noqa: E731
    assert covered(curved) > covered(flat) * 1.03  # the icosahedron bulges towards the sphere
    scene.shaderdemo.wireframe.enabled = True
    wire = lambda img: np.all(img[..., :3] < 0.01, axis=-1).sum()  # noqa: E731
    dense = wire(addon.render_image(scene, 96, 96))
    ob.shaderdemo.tessellation.enabled = False
    coarse = wire(addon.render_image(scene, 96, 96))
    assert dense > 2 * coarse


def test_wave_applies_after_subdivision(addon, scene):
    from mathutils import Euler

    ortho_camera(scene, 3.0, location=(0.0, -5.0, 5.0), rotation=Euler((0.785, 0.0, 0.0)))
    plane = mesh_object(scene, "Quad", lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=1.0))
    settings = plane.shaderdemo
    settings.wave.enabled, settings.wave.height, settings.wave.length = True, 0.2, 1.0
    sun(scene, "Key", (1, 1, 1), (0.3, -0.5, 1.0), 0.5)
    coarse = addon.render_image(scene, 64, 64)
    settings.tessellation.enabled = True
    settings.tessellation.edge_factor = settings.tessellation.inside_factor = 16.0
    fine = addon.render_image(scene, 64, 64)
    # one quad's four vertices can only tilt it; subdivided, it shows bands of light and shade
    row_fine, row_coarse = fine[32, 16:48, 0], coarse[32, 16:48, 0]  # across the crests (along X)
    assert np.ptp(row_fine) > 0.1 and np.ptp(row_fine) > 5 * np.ptp(row_coarse)
