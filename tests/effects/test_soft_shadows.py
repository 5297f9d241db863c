"""Soft shadows from a light's size (effects/shadows/softness.py, shadow_lib.glsl shadow_soft_compare): the
penumbra's 10-90 % width across a straight edge within 20 % of Cycles' on a sweep of sun angles, spot radii
and distances, and of EEVEE's for the spots (benchmarks/eevee_soft_shadows.py, held in
tests/data/eevee_soft_shadows.json; EEVEE's sun penumbrae are 0.70-0.80 of Cycles' and the geometry's); a light of
size 0 stays hard with the soft lookup not compiled in; a huge light, a sun's angle of 180 degrees and a
receiver touching its occluder stay finite."""

from __future__ import annotations

import json
import math

import bpy
import numpy as np
import pytest
from helpers import soft_shadow_cases as cases
from helpers.paths import DATA
from helpers.renders import render_to_exr
from helpers.scenes import in_blender_units

from shaderdemo_addon.effects.shadows import softness

TOLERANCE = 0.2  # of Cycles' (and for spots EEVEE's) width
PIXEL = cases.VIEW / cases.SIZE[0]


def eevee():
    return json.loads((DATA / cases.DATA).read_text())


def profile(addon, scene, tmp_path, case):
    in_blender_units(scene)
    occluder = cases.build(scene, case)
    count = iter(range(100))
    return cases.profile(lambda s: render_to_exr(s, tmp_path / f"f12_{next(count)}.exr"), scene, occluder)


@pytest.mark.parametrize("case", cases.CASES, ids=cases.case_name)
def test_the_penumbra_is_as_wide_as_cycles_and_a_spots_as_eevees(addon, scene, tmp_path, case):
    """Within TOLERANCE of Cycles' width, and a spot's of EEVEE's too (EEVEE's sun penumbrae measure 0.70-0.80
    of Cycles', which follow the disc's geometry, so ours are 1.06-1.42x EEVEE's there: docs/benchmarks.md,
    "Soft and alpha shadows"); within a pixel where the penumbra is a few pixels wide."""
    visibility = profile(addon, scene, tmp_path, case)
    name = cases.case_name(case)
    references = [eevee()["cycles"][name]["width"]] + ([eevee()["cases"][name]["width"]] if case[0] == "SPOT" else [])
    width = cases.penumbra_width(visibility)
    assert np.isfinite(visibility).all() and visibility.min() < 0.05 and visibility.max() > 0.95
    for reference in references:
        assert abs(width - reference) <= max(TOLERANCE * reference, PIXEL), (width, reference)
    (shadow,) = addon.last_frame_stats()["shadow_maps"]
    assert shadow["soft"] and addon.last_frame_stats()["warnings"] == []
    assert any("soft=1" in name for name in addon.render.renderer.get_renderer().shaders.compiled_names)


def test_a_light_of_size_zero_stays_hard_and_compiles_no_soft_lookup(addon, scene, tmp_path):
    """Its edge within about a pixel, as before soft shadows; no variant with the soft lookup."""
    addon.render.renderer.get_renderer().shaders.clear()
    for case in (("SPOT", 0.0, 1.0, 4.0), ("SUN", 0.0, 0.5, 0.0)):
        bpy.data.batch_remove(list(scene.objects))  # the next case's objects keep their names
        visibility = profile(addon, scene, tmp_path, case)
        assert cases.penumbra_width(visibility) < 2.5 * PIXEL
        (shadow,) = addon.last_frame_stats()["shadow_maps"]
        assert not shadow["soft"] and shadow["light_size"] == 0.0
    assert not any("soft=" in name for name in addon.render.renderer.get_renderer().shaders.compiled_names)


@pytest.mark.parametrize("case", [("SPOT", 1000.0, 1.0, 4.0), ("SUN", 180.0, 0.5, 0.0), ("SPOT", 0.5, 1e-4, 4.0),
                                  ("SUN", 20.0, 1e-4, 0.0), ("SPOT", 1e-6, 1.0, 4.0)],
                         ids=["huge radius", "sun at 180 degrees", "spot over a touching occluder",
                              "sun over a touching occluder", "tiny radius"])
def test_hard_cases_stay_finite(addon, scene, tmp_path, case):
    visibility = profile(addon, scene, tmp_path, case)
    assert np.isfinite(visibility).all() and visibility.min() >= 0.0 and visibility.max() <= 1.0 + 1e-5
    if case[2] < 1e-3:  # the receiver touches its occluder: the shadow's edge is hard again
        assert cases.penumbra_width(visibility) < 2.5 * PIXEL
    elif case[1] < 1e-3:
        assert cases.penumbra_width(visibility) < 2.5 * PIXEL
    else:  # the widest penumbra: capped, still a shadow under the occluder's far side
        assert visibility[:8].mean() < 0.6


def test_the_penumbra_mirror():
    """softness.penumbra_texels, the float64 mirror of shadow_lib.glsl's: the geometry, capped, 0 at contact."""
    assert softness.penumbra_texels(0.5, 4.0, 3.0, 0.001, True, 2048) == pytest.approx(0.5 / 4e-3 / 3.0)
    assert softness.penumbra_texels(math.tan(math.radians(10)), 2.0, 1.5, 0.01, False, 2048) == \
        pytest.approx(0.5 * math.tan(math.radians(10)) / 0.01)
    assert softness.penumbra_texels(1e9, 4.0, 1.0, 1e-3, True, 1024) == 1024 * softness.MAX_SHARE
    assert softness.penumbra_texels(0.5, 2.0, 2.0, 1e-3, True, 1024) == 0.0
    assert softness.light_size(type("Sun", (), {"direction_to_light": 0, "angle": math.pi})()) < 1e3


def test_the_last_frame_panel_says_a_map_is_soft(addon, scene, tmp_path):
    from helpers.panels import drawn_labels

    from shaderdemo_addon.blender import ui

    profile(addon, scene, tmp_path, ("SPOT", 0.5, 1.0, 4.0))
    labels = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats, scene)
    assert any(label.startswith("Light") and ": 1 map, " in label and label.endswith(", soft") for label in labels), \
        [label for label in labels if "Light" in label]
