"""Depth precision (docs/manual.md, "Depth"): a plane just in front of another, far from a camera with
a small clip start. Per-object model-view-projection in float64 makes the result independent of the
view direction; wherever a 32-bit depth can tell the planes apart we are right, as Workbench is
(its results on the same sweep: tests/data/workbench_depth.json, from benchmarks/workbench_depth.py);
closer than that, the first drawn stays (the depth test is LESS), as in Workbench."""

from __future__ import annotations

import json

from helpers import depth_cases
import numpy as np
import pytest
from helpers.renders import render_to_exr
from helpers.paths import DATA

WORKBENCH = json.loads((DATA / "workbench_depth.json").read_text())
RESOLVABLE = 0.5  # separation in float32 spacings from which both engines are right in every case


@pytest.mark.parametrize("direction", depth_cases.DIRECTIONS)
def test_the_reported_case_through_f12(addon, scene, tmp_path, direction):
    """Red 2 cm in front of green at 60 m, clip 0.001-1000, the red plane made first (as a user who
    models the front first): the front wins in every direction (was: the back won along +Y and -Z)."""
    depth_cases.build(scene)
    case = (0.001, 1000.0, 60.0, 0.02, "front_first", direction)
    depth_cases.set_case(scene, case)
    image = render_to_exr(scene, tmp_path / "depth.exr", as_active=True)
    assert depth_cases.front_share(image) == 1.0
    assert np.abs(image[8, 8] - [1.0, 0.0, 0.0, 1.0]).max() <= 1e-6


@pytest.mark.parametrize("order", depth_cases.ORDERS)
def test_a_resolvable_gap_through_f12_in_both_orders(addon, scene, tmp_path, order):
    depth_cases.build(scene)
    depth_cases.set_case(scene, (0.001, 1e6, 10.0, 0.1, order, "oblique"))  # 16 float32 spacings apart
    assert depth_cases.separation_in_ulps((0.001, 1e6, 10.0, 0.1)) > 10
    assert depth_cases.front_share(render_to_exr(scene, tmp_path / "depth.exr", as_active=True)) == 1.0


def test_sweep_at_least_workbench_wherever_a_32_bit_depth_can_tell(addon, scene):
    depth_cases.build(scene)
    ours, unresolvable = {}, []
    for case in depth_cases.cases():
        depth_cases.set_case(scene, case)
        ours[depth_cases.key(case)] = depth_cases.front_share(addon.render_image(scene))
        if depth_cases.separation_in_ulps(case) < RESOLVABLE:
            unresolvable.append(depth_cases.key(case))
    assert set(ours) == set(WORKBENCH)  # the sweep the Workbench numbers were measured on
    wrong = [k for k in ours if k not in unresolvable and ours[k] < 1.0]
    assert not wrong, wrong
    assert all(WORKBENCH[k] == 1.0 for k in ours if k not in unresolvable)  # Workbench too, nothing better
    # Closer than float32 can tell, neither engine can be right but by luck; the count stays stated.
    assert len(unresolvable) == 270, len(unresolvable)
