"""Area lights as a user sets them up, through F12 (bpy.ops.render.render(write_still=True)): the diffuse
floor and the Principled highlight against EEVEE's numbers (benchmarks/eevee_area_lights.py ->
tests/data/eevee_area_lights.json), what is warned (spread) and what no longer is (the light itself), an
animation of a moving light, and a frame after another render path in the same process."""

from __future__ import annotations

import json
import math

import bpy
import numpy as np
import pytest

from helpers import area_light_cases as cases
from helpers import light_unit_cases, principled_cases
from helpers.paths import TESTS
from helpers.renders import load_exr, render_to_exr
from helpers.scenes import in_blender_units, remove_light

EEVEE = json.loads((TESTS / "data" / "eevee_area_lights.json").read_text())
FLOOR = {row["label"]: row for row in EEVEE["floor"]}
HIGHLIGHT = {row["label"]: row for row in EEVEE["highlight"]}
FLOOR_TOLERANCE = 0.02  # ours / EEVEE on the diffuse floor (measured: within 0.2 % but for known_off)


def known_off(label: str) -> tuple[str, float]:
    """Why a floor case is not within 2 % of EEVEE, and the ratio ours / EEVEE stored ('', 1) when it is
    (docs/manual.md, "Area lights")."""
    row = FLOOR[label]
    if "crossing the horizon" in label or "below the horizon" in label:
        return ("EEVEE clips a light at the horizon approximately (its LTC sphere fit); ours exactly, as "
                "Cycles", row["ours"] / row["eevee"])
    return "", 1.0


@pytest.fixture
def floor_scene(scene):
    light_unit_cases.plane_scene(scene)
    return in_blender_units(scene)


def f12_value(scene, path) -> float:
    image = render_to_exr(scene, path)
    return float(image[..., :3].mean())


def test_f12_matches_eevee_on_the_diffuse_floor(addon, floor_scene, tmp_path):
    """Every floor case: shape x size x distance x tilt, spread (EEVEE does not draw it: nor do we), size 0
    (no light), 1 cm, 100 m, an axis 0; within 2 % of EEVEE (0 where it is 0), or the ratio measured."""
    for case in cases.floor_cases():
        light = cases.add_area_light(floor_scene, case)
        value = f12_value(floor_scene, tmp_path / "floor.exr")
        remove_light(light)
        row = FLOOR[case["label"]]
        assert np.isfinite(value)
        if row["eevee"] == 0.0:
            assert value == 0.0, case["label"]
            continue
        why, ratio = known_off(case["label"])
        assert value / row["eevee"] == pytest.approx(ratio, rel=FLOOR_TOLERANCE if not why else 0.005), \
            (case["label"], value, row["eevee"], why)


def highlight_expected(case: dict) -> tuple[float, float]:
    """(ours / EEVEE of the sphere's disc mean, tolerance): a dielectric within 2 % (measured 0.6 %), a metal
    within 3 % (+1.9 % at roughness 0.1, -2.8 % at 0.3, -1.1 % at 1), but at roughness 0.6 13.5 % above
    EEVEE: EEVEE's LTC lobe loses its part below the horizon (the point light's case, docs/manual.md,
    "Principled shading"); the brute-force integral over the light is within 1.1 % of ours there
    (tests/effects/test_area_lights.py)."""
    if case["metallic"] == 0.0:
        return 1.0, 0.02
    if case["roughness"] == 0.6:
        return 1.135, 0.02
    return 1.0, 0.03


@pytest.mark.parametrize("label", list(HIGHLIGHT))
def test_f12_highlight_matches_eevee(addon, scene, tmp_path, label):
    sphere = principled_cases.build(scene)
    case = HIGHLIGHT[label]["case"]
    light = cases.set_highlight_case(scene, sphere, case)
    disc, _ = principled_cases.means(render_to_exr(scene, tmp_path / "highlight.exr"))
    remove_light(light)
    assert np.isfinite(disc).all()
    ratio, tolerance = highlight_expected(case)
    assert np.allclose(np.asarray(disc) / HIGHLIGHT[label]["eevee"][0], ratio, rtol=tolerance), \
        (label, disc, HIGHLIGHT[label]["eevee"][0])


def warnings_of(addon) -> list[str]:
    return addon.last_frame_stats()["warnings"]


def test_an_area_light_is_drawn_not_warned_and_its_spread_is_named(addon, floor_scene, tmp_path):
    case = dict(shape="SQUARE", size=1.0, size_y=1.0, height=1.0, tilt=0.0, spread=180.0, facing=True, shift=0.0)
    light = cases.add_area_light(floor_scene, case, "Softbox")
    assert f12_value(floor_scene, tmp_path / "a.exr") > 10.0
    assert not any("Softbox" in w for w in warnings_of(addon))
    assert addon.last_frame_stats()["local_lights"] == 1
    light.data.spread = math.radians(30.0)
    f12_value(floor_scene, tmp_path / "b.exr")
    assert [w for w in warnings_of(addon) if "Softbox" in w] == [
        "light 'Softbox': spread = 30 deg (Cycles' emission cone) is not drawn: the light emits over its whole "
        "hemisphere, as EEVEE draws it"]


def test_an_animation_of_a_moving_light_and_a_frame_after_another_path(addon, floor_scene, tmp_path):
    """The light rises from 1 m to 3 m over frames 1-3: each frame written by the animation render is the
    value an F12 of that frame gives (EEVEE's numbers at 1 m and 3 m at its ends); a render_image of the
    viewport's depsgraph first, in the same process, changes none of it."""
    case = dict(shape="SQUARE", size=1.0, size_y=1.0, height=1.0, tilt=0.0, spread=180.0, facing=True, shift=0.0)
    light = cases.add_area_light(floor_scene, case)
    for frame, z in ((1, 1.0), (3, 3.0)):
        light.location.z = z
        light.keyframe_insert("location", frame=frame)
    addon.render_image(floor_scene, viewport=True)
    floor_scene.frame_start, floor_scene.frame_end = 1, 3
    floor_scene.render.filepath = str(tmp_path / "frame_")
    settings = floor_scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    bpy.ops.render.render(animation=True, scene=floor_scene.name)
    values = [float(load_exr(tmp_path / f"frame_{f:04d}.exr")[..., :3].mean()) for f in (1, 2, 3)]
    assert values[0] == pytest.approx(FLOOR["square 1 m at 1 m, 0 deg"]["eevee"], rel=FLOOR_TOLERANCE)
    assert values[2] == pytest.approx(FLOOR["square 1 m at 3 m, 0 deg"]["eevee"], rel=FLOOR_TOLERANCE)
    assert values[0] > values[1] > values[2]
    floor_scene.frame_set(2)  # the user's F12 of the scene on screen at frame 2
    assert float(render_to_exr(floor_scene, tmp_path / "two.exr", as_active=True)[..., :3].mean()) == \
        pytest.approx(values[1], rel=1e-5)
