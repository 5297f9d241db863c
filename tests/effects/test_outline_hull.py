"""The inverted hull on concave, flat-shaded and crease-rich meshes (a flat-shaded Suzanne, a
bevelled block with a pocket and a groove) and on a cube and a sphere, three angles each, pixel
and world widths, against the exact distance to the silhouette of the same render without the
outline (tests/helpers/outlines.py): no spike past width + 2 px (the mitre limit), nothing inside
the silhouette but a self-occluding contour's own outline (the depth offset), the ring closed."""

from __future__ import annotations

import bpy
import pytest
from helpers.outlines import ANGLES, BLUE_BACKGROUND, MAGENTA, MESHES, depth_steps, inspector_far, outline_quality
from helpers.scenes import ortho_camera, sun

WIDTH, SCALE = 160, 120
ASKED_PX = 3.0
MOST_FAR = {"suzanne": 2}  # outline pixels past width + 2 px over 6 renders (before the mitre limit: 593)


def measure(addon, scene, kind, **outline):
    scene.shaderdemo.background_color = BLUE_BACKGROUND
    camera = ortho_camera(scene, 3.0)
    sun(scene, "Key", (1, 1, 1), (0.5, 0.3, 1.0), 0.8)
    ob = MESHES[kind](scene)
    ob.shaderdemo.shading_model, ob.shaderdemo.outline.color = "CEL", tuple(MAGENTA)
    for name, value in outline.items():
        setattr(ob.shaderdemo.outline, name, value)
    results = []
    for rotation in ANGLES:
        ob.rotation_euler = rotation
        ob.shaderdemo.outline.enabled = False
        plain = addon.render_image(scene, WIDTH, SCALE)
        scene.shaderdemo.inspector.stage = "SCENE_DEPTH"
        depth = addon.render_image(scene, WIDTH, SCALE)[..., 0]
        scene.shaderdemo.inspector.stage = "FINAL"
        steps = depth_steps(depth, inspector_far(ob, camera), 3.0 / WIDTH)
        ob.shaderdemo.outline.enabled = True
        for mode, width in (("PIXELS", ASKED_PX), ("WORLD", ASKED_PX * 3.0 / WIDTH)):
            ob.shaderdemo.outline.width, ob.shaderdemo.outline.width_mode = width, mode
            results.append(outline_quality(plain, addon.render_image(scene, WIDTH, SCALE), steps, ASKED_PX))
    return results


@pytest.mark.parametrize("kind", MESHES)
def test_hull_outline_is_clean(addon, scene, kind):
    results = measure(addon, scene, kind)
    assert sum(r["far"] for r in results) <= MOST_FAR.get(kind, 0), results
    assert all(r["inside_off_contour"] == 0 for r in results), results
    assert all(r["ring"] == 1.0 for r in results), results  # closed: the 2-px ring fully covered


def test_without_the_mitre_limit_and_depth_offset_the_outline_is_not_clean(addon, scene):
    """What the two settings fix (the issue's spikes at the ears and lines across the face)."""
    results = measure(addon, scene, "suzanne", mitre_limit=16.0, depth_offset=0.0)
    assert sum(r["far"] for r in results) > 50 and sum(r["inside_off_contour"] for r in results) > 20, results


def test_smoothed_hull_normals_are_clean_too(addon, scene):
    results = measure(addon, scene, "cad_block", hull_normals="SMOOTHED")
    assert sum(r["far"] for r in results) == 0 and all(r["inside_off_contour"] == 0 for r in results), results
    assert all(r["ring"] == 1.0 for r in results), results


def test_the_crease_rich_block_is_concave_and_flat_shaded(addon, scene):
    import bmesh

    ob = MESHES["cad_block"](scene)
    assert len(ob.data.polygons) > 60 and not any(p.use_smooth for p in ob.data.polygons)
    bm = bmesh.new()
    bm.from_mesh(ob.data)
    concave = sharp = 0
    for edge in bm.edges:
        if len(edge.link_faces) == 2:
            a, b = edge.link_faces
            sharp += a.normal.dot(b.normal) < 0.9  # a crease: faces more than ~26 degrees apart
            concave += (b.calc_center_median() - a.calc_center_median()).dot(a.normal) > 1e-4
    bm.free()
    assert sharp > 40 and concave >= 8, (sharp, concave)  # the pocket's and the groove's rims


def test_the_hull_buffer_is_32_bytes_a_corner(addon, scene):
    """The hull's four inputs as snorm int16 (hull.py: compact_hull), not 14 float32 (56 bytes)."""
    ob = MESHES["suzanne"](scene)
    ob.shaderdemo.shading_model = "CEL"
    ortho_camera(scene, 3.0)
    addon.render_image(scene, 64, 48)
    assert addon.last_frame_stats()["outline_hull_bytes"] == 0  # no outline: no hull
    ob.shaderdemo.outline.enabled = True
    addon.render_image(scene, 64, 48)
    corners = len(ob.data.loops)  # the vertex buffers are per mesh corner
    assert addon.last_frame_stats()["outline_hull_bytes"] == 32 * corners


def test_the_compact_hull_decodes_to_the_float_hull(addon, scene):
    """What outline_vert.glsl reads back from the int16 hull: the unit vectors to 3.1e-5, the push to 6.2e-5
    (of 1..4 widths), the count of distinct normals exactly, on the crease-rich block and a smooth sphere."""
    import numpy as np

    from shaderdemo_addon.effects.outline.hull import HULL_FACE_SLOTS, HULL_PUSH_CAP, compact_hull, hull_attributes
    from shaderdemo_addon.scene.mesh_read import extract_mesh

    for kind in ("cad_block", "sphere"):
        ob = MESHES[kind](scene)
        exact = hull_attributes(*extract_mesh(ob.data).welded())
        decoded = {name: values.astype(np.float32) / np.float32(32767.0)
                   for name, values in compact_hull(exact).items()}
        for name in ("hull", "hull_a", "hull_b", "hull_c"):
            assert np.abs(decoded[name][:, :3] - exact[name][:, :3]).max() <= 3.1e-5, (kind, name)
        assert np.abs(decoded["hull"][:, 3] * HULL_PUSH_CAP - exact["hull"][:, 3]).max() <= 6.2e-5
        count = np.floor(decoded["hull_a"][:, 3] * np.float32(HULL_FACE_SLOTS + 1) + 0.5)
        assert np.array_equal(count, exact["hull_a"][:, 3]) and count.max() == (3 if kind == "cad_block" else 1), kind
        bpy.data.objects.remove(ob)
