"""Scene features as EEVEE and Workbench draw them (issue "Surfaces as the Principled BSDF says", findings
4-7, 9, 10), each through F12 (`bpy.ops.render.render(write_still=True)`) on a scene built as a user
builds it (tests/helpers/scene_feature_cases.py) against the numbers benchmarks/eevee_scene_features.py
measured (EEVEE and Workbench are not run here): point clouds of small and varying radii, Backface
Culling for the camera and for shadows (mirrored objects too), Show Backface, the view layer's
Material Override, World Override, Sky and Surfaces, volume-only materials and Mesh to Volume
(nothing drawn, warned), particle hair (named), a missing image (magenta)."""

from __future__ import annotations

import json

import bpy
import numpy as np
import pytest

from helpers import scene_feature_cases as cases
from helpers.paths import DATA
from helpers.renders import render_to_exr

# benchmarks/eevee_scene_features.py on Blender 5.0.1, llvmpipe, one unjittered sample, filter 0: the
# covered share of the frame (point clouds, hair), RGBA means (backface: the whole frame; the others: the
# centre, scene_feature_cases.centre), the three planes (override), the corner and the centre (world).
# EEVEE keeps half floats: 0.8 -> 0.80029.
EEVEE = {
    'points varying': [0.138306],
    'points perspective': [0.039795],
    'points default radius': [0.038513],
    'backface away, culled': [0.0, 0.0, 0.0, 0.0],
    'backface away, not culled': [0.35152, 0.35152, 0.03893, 0.39062],
    'backface facing, culled': [0.35152, 0.35152, 0.03893, 0.39062],
    'backface mirrored, culled': [0.35152, 0.35152, 0.03893, 0.39062],
    'show backface on': [0.75, 0.75, 0.75, 0.75],
    'show backface off': [0.5, 0.5, 0.5, 0.5],
    'shadow culling on': [1.0, 1.0, 1.0, 1.0],
    'shadow culling off': [0.0, 0.0, 0.0, 1.0],
    'material override': [[0.09967, 0.80029, 0.19934, 1.0], [0.09967, 0.80029, 0.19934, 1.0],
                          [0.09967, 0.80029, 0.19934, 1.0]],
    'volume cube': [0.06784, 0.06784, 0.06735, 0.54974],
    'fog box': [0.5986, 0.5986, 0.59546, 1.0],
    'missing image': [1.0, 0.0, 1.0, 1.0],
    'world override': [[0.59961, 0.09998, 0.09998, 1.0], [1.27539, 0.87988, 0.87988, 1.0]],
    'no sky': [[0.0, 0.0, 0.0, 1.0], [0.80029, 0.80029, 0.80029, 1.0]],
    'no surfaces': [[0.2998, 0.2998, 0.2998, 1.0], [0.2998, 0.2998, 0.2998, 1.0]],
}
WORKBENCH_COVERED = {'points varying': 0.138306, 'points perspective': 0.039795, 'points default radius': 0.038513,
                     'particle hair': 0.234375}
# Before: the 80-triangle sphere of each point covered 0.193, 0.075 and 0.056 (IoU with Workbench's pixels
# 0.72, 0.53, 0.69). Now the shape is Blender's and one sample's pixels are Workbench's and EEVEE's exactly
# (IoU 1.0 measured); held to IoU >= 0.95 and the covered share within 2 %.
POINTS_IOU, POINTS_SHARE = 0.95, 0.02
TOLERANCE = 2e-3  # EEVEE's half floats (at most 5e-4 apart here) and llvmpipe's rasterisation


def f12(scene, tmp_path, name="f12") -> np.ndarray:
    return render_to_exr(scene, tmp_path / f"{name}.exr", as_active=True).astype(np.float64)


@pytest.fixture
def feature_scene(scene):
    """conftest's empty scene; the materials, worlds, images and node groups made go with it."""
    before = {kind: set(getattr(bpy.data, kind)) for kind in ("materials", "worlds", "images", "node_groups")}
    yield scene
    scene.view_layers[0].material_override = None
    scene.view_layers[0].world_override = None
    for ob in list(scene.objects):
        bpy.data.objects.remove(ob)
    for kind, old in before.items():
        bpy.data.batch_remove([d for d in getattr(bpy.data, kind) if d not in old])


def _warnings(addon) -> list[str]:
    return addon.last_frame_stats()["warnings"]


@pytest.mark.parametrize("name", list(cases.POINT_CASES))
def test_point_clouds_cover_what_workbench_and_eevee_cover(addon, feature_scene, tmp_path, name):
    """Finding 9: a point cloud of radii 0.0001-0.05 covered 7.7 % of the frame against EEVEE's and
    Workbench's 5.4 %: both draw each point as a camera-facing half octahedron, a square of diagonal
    2 x radius (2 r^2: 0.64 of the disc), not as a sphere; no minimum size or radius default was at fault."""
    cases.POINT_CASES[name](feature_scene)
    covered = cases.coverage(f12(feature_scene, tmp_path))
    masks = json.loads((DATA / "scene_features.json").read_text())["masks"][name]
    reference = cases.unpack_mask(masks["workbench"], masks["shape"])
    assert cases.iou(covered, reference) >= POINTS_IOU
    assert abs(covered.mean() - WORKBENCH_COVERED[name]) <= POINTS_SHARE * WORKBENCH_COVERED[name]
    assert WORKBENCH_COVERED[name] == EEVEE[name][0]  # the two engines agree exactly


@pytest.mark.parametrize("name, culling, facing_up, mirrored", [
    ("backface away, culled", True, False, False), ("backface away, not culled", False, False, False),
    ("backface facing, culled", True, True, False), ("backface mirrored, culled", True, True, True)])
def test_backface_culling(addon, feature_scene, tmp_path, name, culling, facing_up, mirrored):
    """Finding 5: Material > Settings > Backface Culling > Camera drops the faces turned away from the
    camera; a mirrored object's (X scale -1) faces are the side its normals give, as Blender draws them.
    A plane facing away drew (0.9, 0.9, 0.1) where EEVEE draws nothing."""
    cases.backface(feature_scene, culling, facing_up, mirrored)
    got = f12(feature_scene, tmp_path).reshape(-1, 4).mean(axis=0)
    np.testing.assert_allclose(got, EEVEE[name], atol=TOLERANCE)
    if name == "backface away, culled":
        assert not got.any()  # nothing at all


@pytest.mark.parametrize("show", [True, False])
def test_show_backface(addon, feature_scene, tmp_path, show):
    """Finding 5: a Blended sphere (coverage 0.5, emission 1) with Show Backface off blends only its nearest
    surface, 0.5, as EEVEE; on, the back layer shows through, 0.75 (ours was 0.75 both ways)."""
    cases.show_backface_sphere(feature_scene, show)
    got = cases.centre(f12(feature_scene, tmp_path))
    np.testing.assert_allclose(got, EEVEE[f"show backface {'on' if show else 'off'}"], atol=TOLERANCE)


@pytest.mark.parametrize("culling", [True, False])
def test_shadow_backface_culling(addon, feature_scene, tmp_path, culling):
    """Backface Culling > Shadow: a square facing away from the sun casts no shadow (the floor under it lit,
    1.0), as EEVEE; off, it shadows the floor (0). The shadow map follows the setting (its key holds it)."""
    cases.shadow_culling(feature_scene, culling)
    got = cases.centre(f12(feature_scene, tmp_path))
    np.testing.assert_allclose(got, EEVEE[f"shadow culling {'on' if culling else 'off'}"], atol=TOLERANCE)
    roof = next(m for m in bpy.data.materials if m.name.startswith("Roof") and m.users)
    roof.use_backface_culling_shadow = not culling  # the same scene again: the map is drawn anew
    got = cases.centre(f12(feature_scene, tmp_path, "again"))
    np.testing.assert_allclose(got, EEVEE[f"shadow culling {'off' if culling else 'on'}"], atol=TOLERANCE)


def test_material_override(addon, feature_scene, tmp_path):
    """Finding 6: View Layer > Material Override draws every object with it, one without material slots
    too, as EEVEE (ours drew red, grey and blue)."""
    cases.material_override(feature_scene)
    got = cases.thirds(f12(feature_scene, tmp_path))
    np.testing.assert_allclose(got, EEVEE["material override"], atol=TOLERANCE)


@pytest.mark.parametrize("name, build", [("world override", cases.world_override), ("no sky", cases.no_sky),
                                         ("no surfaces", cases.no_surfaces)])
def test_view_layer_world_options(addon, feature_scene, tmp_path, name, build):
    """The view layer's World Override lights and shows its World; Sky off (Filter > Environment) leaves a
    black background that lights nothing; Surfaces off draws no object; as EEVEE (ours ignored all three)."""
    build(feature_scene)
    got = cases.corner_and_centre(f12(feature_scene, tmp_path))
    # EEVEE lights with its World probe: 1.2754 where C x albedo + the sun gives 1.28 (0.4 %); the light
    # units' tests allow 1 % of it (tests/scene/test_light_units.py)
    np.testing.assert_allclose(got, EEVEE[name], atol=TOLERANCE, rtol=1e-2)


def test_a_volume_only_material_draws_nothing_and_is_named(addon, feature_scene, tmp_path):
    """Finding 4: a cube whose material has only a Volume output was an opaque black box (alpha 1).
    Volumes are not drawn: nothing of it is (EEVEE's scattering gives alpha 0.55 at its centre), with a
    warning naming the object and the material."""
    cases.volume_cube(feature_scene)
    image = f12(feature_scene, tmp_path)
    assert not image.any()
    assert "object 'FogCube': material 'Fog' has only a Volume output" in " ".join(_warnings(addon))


def test_a_fog_box_leaves_the_shot_as_it_is(addon, feature_scene, tmp_path):
    """Finding 4: a volume-only box around the shot blacked it out (0, opaque); now the shot is drawn as
    without the box (0.8; EEVEE's fog dims it to 0.60: the error of not drawing volumes), warned."""
    cases.fog_box(feature_scene)
    got = cases.centre(f12(feature_scene, tmp_path))
    np.testing.assert_allclose(got, [0.8, 0.8, 0.8, 1.0], atol=1e-5)
    assert abs(got[0] - EEVEE["fog box"][0]) > 0.1  # what the fog would do, not drawn
    assert "object 'FogBox': material 'Haze' has only a Volume output" in " ".join(_warnings(addon))


def test_mesh_to_volume_is_named(addon, feature_scene, tmp_path):
    """Finding 4: Geometry Nodes' Mesh to Volume was silently not drawn; it is still not drawn, and named
    with its material."""
    cases.mesh_to_volume(feature_scene)
    assert not f12(feature_scene, tmp_path).any()
    assert any("object 'Cloud': its volume (material 'Cloud fog') is not drawn" in w for w in _warnings(addon))


def test_particle_hair_is_named(addon, feature_scene, tmp_path):
    """Finding 7: particle hair (Workbench covers 0.23 of this frame with it) is not drawn, and is now named
    with its object and particle system; hidden from renders, or with the layer's Strands off, it is not."""
    cases.particle_hair(feature_scene)
    f12(feature_scene, tmp_path)
    skipped = addon.last_frame_stats()["skipped"]
    assert {"object": "Furry", "reason": "particle system 'Fur' (hair, 300 strands) is not drawn"} in skipped
    feature_scene.view_layers[0].use_strand = False
    f12(feature_scene, tmp_path, "no strands")
    assert not addon.last_frame_stats()["skipped"]


def test_a_missing_image_draws_magenta(addon, feature_scene, tmp_path):
    """Finding 10: an Image Texture whose file is missing drew white; EEVEE draws magenta (1, 0, 1), as
    ours now does, with the warning kept."""
    cases.missing_image(feature_scene, tmp_path)
    got = cases.centre(f12(feature_scene, tmp_path))
    np.testing.assert_allclose(got, EEVEE["missing image"], atol=TOLERANCE)
    assert any("image 'Lost' could not be loaded" in w and "magenta" in w for w in _warnings(addon))
