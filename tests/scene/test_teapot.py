"""The Utah teapot (Add > Mesh > Teapot): closed where Newell's patches are, outward normals that
match its geometry, the patch evaluation against an independent de Casteljau reference, and a
teapot in every demo scene."""

from __future__ import annotations

import bmesh
import bpy
import numpy as np
import pytest
from mathutils.kdtree import KDTree

HEIGHT = 2.0


def _de_casteljau(control: np.ndarray, u: float, v: float) -> np.ndarray:
    """A patch point by repeated linear interpolation (float64): a different algorithm from the
    Bernstein products under test."""
    def curve(points, t):
        while len(points) > 1:
            points = (1.0 - t) * points[:-1] + t * points[1:]
        return points[0]
    return curve(np.array([curve(row, v) for row in control]), u)


def _winding_number(triangles: np.ndarray, point) -> float:
    """Generalised winding number (Van Oosterom-Strackee solid angles): 1 inside an outward-facing
    surface, 0 outside; fractional near its openings."""
    a, b, c = (triangles[:, k] - np.asarray(point, np.float64) for k in range(3))
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    det = np.einsum("ij,ij->i", a, np.cross(b, c))
    den = la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", b, c) * la + np.einsum("ij,ij->i", c, a) * lb
    return float(np.arctan2(det, den).sum() * 2.0 / (4.0 * np.pi))


@pytest.fixture
def teapot_object(addon, scene):
    with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
        assert bpy.ops.mesh.shaderdemo_teapot_add(resolution=12, height=HEIGHT) == {"FINISHED"}
    (ob,) = scene.objects  # the scene fixture starts empty
    return ob


def test_add_mesh_menu_has_the_teapot(addon):
    assert addon.blender.operators._add_mesh_menu in bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()


def test_teapot_is_closed_where_the_patches_are(teapot_object):
    bm = bmesh.new()
    bm.from_mesh(teapot_object.data)
    try:
        n = 12
        assert len(bm.faces) == 32 * n * n  # pole rows become triangles, none vanish
        assert all(len(e.link_faces) in (1, 2) for e in bm.edges)
        boundary = [e for e in bm.edges if e.is_boundary]
        # open ends of the data: the body's opening and the lid's rim (4 patches each), both ends of
        # the handle and of the spout (2 patches each): 4n + 4n + 4 * 2n edges; every seam is welded
        assert len(boundary) == 16 * n
        loops, seen = 0, set()
        adjacent = {}
        for e in boundary:
            for v in e.verts:
                adjacent.setdefault(v.index, []).append(e)
        assert all(len(edges) == 2 for edges in adjacent.values())  # boundaries are simple closed loops
        for e in boundary:
            if e.index in seen:
                continue
            loops += 1
            stack = [e]
            while stack:
                edge = stack.pop()
                if edge.index in seen:
                    continue
                seen.add(edge.index)
                stack += [o for v in edge.verts for o in adjacent[v.index] if o.index not in seen]
        assert loops == 6
        tree = KDTree(len(bm.verts))
        for v in bm.verts:
            tree.insert(v.co, v.index)
        tree.balance()
        close = [v.index for v in bm.verts if tree.find_n(v.co, 2)[1][2] < 1e-4 * HEIGHT]
        # no unwelded duplicates along a seam; one coincident pair: the handle's lower end touches
        # the body at a control point both name, and is kept apart (its own normal)
        assert len(close) == 2
    finally:
        bm.free()


def test_teapot_normals_are_consistent_outward_and_match_its_geometry(teapot_object, addon):
    mesh = teapot_object.data
    bm = bmesh.new()
    bm.from_mesh(mesh)
    try:
        assert all(e.is_contiguous for e in bm.edges if not e.is_boundary)  # neighbours wind alike
        bmesh.ops.triangulate(bm, faces=bm.faces)
        triangles = np.array([[v.co for v in f.verts] for f in bm.faces], np.float64)
    finally:
        bm.free()
    # outward: inside the body, the handle's and the spout's tubes the winding number is ~1
    control = addon.scene.teapot.control_points() * (HEIGHT / addon.scene.teapot.DATA_HEIGHT)
    ring = lambda patches: addon.scene.tessellation.bicubic_patches(control[patches], np.linspace(0, 1, 9))[0][:, 4].reshape(-1, 3).mean(0)  # noqa: E731
    assert _winding_number(triangles, (0.0, 0.0, 0.4 * HEIGHT)) > 0.98
    assert _winding_number(triangles, ring([12, 13])) > 0.9  # handle
    assert _winding_number(triangles, ring([16, 17])) > 0.9  # spout
    assert abs(_winding_number(triangles, (0.0, 0.0, 2.0 * HEIGHT))) < 0.02
    # the custom (analytic) normals agree with the faces' winding and with Blender's own estimate
    corner = np.empty(len(mesh.loops) * 3, np.float32)
    mesh.corner_normals.foreach_get("vector", corner)
    corner = corner.reshape(-1, 3)
    face = np.empty(len(mesh.polygons) * 3, np.float32)
    mesh.polygons.foreach_get("normal", face)
    loop_face = np.repeat(np.arange(len(mesh.polygons)), [p.loop_total for p in mesh.polygons])
    agreement = np.einsum("ij,ij->i", corner, face.reshape(-1, 3)[loop_face])
    assert agreement.min() > 0.5 and np.median(agreement) > 0.99
    assert np.allclose(np.linalg.norm(corner, axis=1), 1.0, atol=1e-5)


def test_teapot_points_lie_on_the_bezier_patches(addon):
    geometry = addon.scene.teapot.teapot_geometry(resolution=2, height=addon.scene.teapot.DATA_HEIGHT)
    control = addon.scene.teapot.control_points()
    for patch in range(32):
        for u, v in ((0.5, 0.5), (0.0, 0.5), (1.0, 1.0)):
            expected = _de_casteljau(control[patch], u, v)
            assert np.linalg.norm(geometry.positions - expected, axis=1).min() < 1e-12, (patch, u, v)
    uvs = geometry.loop_uvs
    assert np.isfinite(uvs).all() and uvs.min() >= 0.0 and uvs.max() <= 1.0
    assert np.isfinite(geometry.normals).all()


def test_teapot_rejects_bad_input_with_a_clear_error(addon):
    for resolution, height in ((0, 1.0), (addon.scene.teapot.MAX_RESOLUTION + 1, 1.0), (8, 0.0), (8, float("nan"))):
        with pytest.raises(ValueError, match="teapot"):
            addon.scene.teapot.teapot_geometry(resolution, height)


def test_teapot_renders_in_every_demo(addon):
    for demo_id in addon.demos.DEMOS:
        scene = addon.demos.demo_scene(demo_id)
        without = addon.render_image(scene, 64, 36)
        passes = addon.last_frame_stats()["passes"]
        pot = None
        if demo_id != "SHADOWS":  # between the camera and the demo's subject at the origin, in view
            camera = np.array(scene.camera.matrix_world.translation)
            height = 0.12 * np.linalg.norm(camera)
            pot = addon.demos.add_teapot(scene, "Test Teapot", resolution=6, height=height)
            pot.location = 0.4 * camera - np.array([0.0, 0.0, height / 2])
        try:
            if pot is None:  # the shadows demo has one already: render without it for the difference
                pot = scene.objects["Teapot"]
                pot.hide_render = True
                with_pot, without = without, addon.render_image(scene, 64, 36)
                pot.hide_render = False
            else:
                with_pot = addon.render_image(scene, 64, 36)
            assert np.isfinite(with_pot).all(), demo_id
            changed = np.abs(with_pot[..., :3] - without[..., :3]).max(axis=-1) > 0.02
            assert changed.mean() > 0.01, demo_id  # the teapot is drawn by every effect's passes
            assert set(passes) <= set(addon.last_frame_stats()["passes"]), demo_id  # the demo's effects still ran
        finally:
            if pot is not None and pot.name == "Test Teapot":
                mesh = pot.data
                bpy.data.objects.remove(pot)
                bpy.data.meshes.remove(mesh)


def test_the_extraction_script_writes_where_the_teapot_reads(addon):
    """scripts/extract_teapot_data.py (run once by a developer) replaces the file the add-on loads."""
    from scripts import extract_teapot_data

    assert extract_teapot_data.OUT == addon.teapot.DATA and addon.teapot.DATA.is_file()
