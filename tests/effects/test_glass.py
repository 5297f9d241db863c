"""Glass before a wall (tests/helpers/glass_cases.py): the pane shows the World through it as EEVEE does
(with its default settings, and with Ray Tracing and the material's Raytraced Transmission on: all
three measured by benchmarks/eevee_glass.py, in tests/data/eevee_glass.json), not the wall behind it as
Cycles does, and says so in the warnings; the wall beside the pane as every renderer draws it."""

from __future__ import annotations

import json

import numpy as np
from helpers import glass_cases as cases
from helpers.paths import DATA
from helpers.renders import render_to_exr
from helpers.scenes import in_blender_units

PEERS = json.loads((DATA / cases.DATA).read_text())["renderers"]
TOLERANCE = 0.06  # of EEVEE's grey through the pane (measured: ours 3.9-5.5 % above it)


def test_the_pane_shows_the_world_as_eevee_does_and_says_it_is_not_the_scene(addon, scene, tmp_path):
    in_blender_units(scene)  # a Blender scene's (the test scene starts in the demo program's units)
    cases.build(scene)
    through, wall = cases.through_pane(render_to_exr(scene, tmp_path / "glass.exr"))
    for name in ("EEVEE", "EEVEE, Ray Tracing on", "EEVEE, Ray Tracing and the glass's Raytraced Transmission on"):
        np.testing.assert_allclose(through, PEERS[name]["through_pane"], rtol=TOLERANCE, err_msg=name)
    assert PEERS["Cycles"]["through_pane"][0] > 3.0 * through[0]  # Cycles refracts the red wall behind
    np.testing.assert_allclose(wall, PEERS["EEVEE"]["wall"], rtol=0.01, atol=1e-3)
    (warning,) = [w for w in addon.last_frame_stats()["warnings"] if "material 'Glass'" in w]
    assert "shows the World through it, not the objects behind" in warning and "as EEVEE" in warning, warning
