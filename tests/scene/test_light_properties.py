"""What a light says besides its colour and power, as EEVEE gives it: Temperature (Blender's own
blackbody colour, Light.temperature_color, at the property's ends too), Exposure, the Diffuse factor
on the diffuse light and the Specular factor on the highlight alone, Cast Shadow and Custom Distance,
against the EEVEE numbers of benchmarks/eevee_light_properties.py (also through F12); NaN through RNA
named and replaced; what a light says that is not drawn is a warning naming the light and the
property, and no default is warned about."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest
from helpers import light_property_cases as cases
from helpers import light_unit_cases as unit_cases
from helpers.scenes import in_blender_units, remove_light
from helpers.renders import render_to_exr

# EEVEE's mean rgb of every case of light_property_cases.py (8x8 renders, 1 sample, 32-bit EXR).
EEVEE = {  # benchmarks/eevee_light_properties.py on Blender 5.0.1, llvmpipe (run once; EEVEE is not run here)
    'point, plain': (2.8125, 2.8125, 2.8125),
    'point, 800 K': (15.25, 0, 0),
    'point, 1000 K': (12.9375, 0.125, 0),
    'point, 2000 K': (7.09375, 1.82812, 0.0625),
    'point, 4000 K': (3.97656, 2.60156, 1.5),
    'point, 6500 K': (2.9375, 2.77344, 2.91406),
    'point, 12000 K': (2.32812, 2.79688, 4.40625),
    'point, 20000 K': (2.32812, 2.79688, 4.40625),
    'point, 2000 K off': (2.8125, 2.8125, 2.8125),
    'point, 2000 K x colour': (3.54688, 1.45312, 0.0546875),
    'point, exposure -2': (0.703125, 0.703125, 0.703125),
    'point, exposure 1': (5.625, 5.625, 5.625),
    'point, exposure 3.5': (31.8125, 31.8125, 31.8125),
    'point, diffuse 0': (0, 0, 0),
    'point, diffuse 0.25': (0.703125, 0.703125, 0.703125),
    'point, diffuse 2.5': (7.03125, 7.03125, 7.03125),
    'point, specular 0': (2.8125, 2.8125, 2.8125),
    'point, 3000 K, exposure 1, diffuse 0.5': (4.98438, 2.375, 0.765625),
    'sun, plain': (0.955078, 0.955078, 0.955078),
    'sun, 2000 K, exposure 1, diffuse 0.25': (1.20312, 0.308594, 0.0078125),
    'spot, plain': (2.8125, 2.8125, 2.8125),
    'spot, 4000 K, exposure -1, diffuse 0.5': (0.994141, 0.650391, 0.375),
    'point, custom distance 4 m': (1.31641, 1.31641, 1.31641),
    'point, custom distance 2.5 m': (0, 0, 0),
    'point, glossy, specular 1': (1.08105, 1.08105, 1.08105),
    'point, glossy, specular 0.5': (0.540527, 0.540527, 0.540527),
    'point, glossy, specular 2': (2.16211, 2.16211, 2.16211),
    'point, glossy, specular 0': (0, 0, 0),
    'point, glossy, diffuse 0': (1.08105, 1.08105, 1.08105),
    'sun, glossy, specular 1': (0.366699, 0.366699, 0.366699),
    'sun, glossy, specular 0.5': (0.18335, 0.18335, 0.18335),
    'sun, blocker, use_shadow True': (0, 0, 0),
    'sun, blocker, use_shadow False': (0.955078, 0.955078, 0.955078),
    'spot, blocker, use_shadow True': (0, 0, 0),
    'spot, blocker, use_shadow False': (2.8125, 2.8125, 2.8125),
}
# EEVEE keeps a colour with one exponent for its three channels and 9-bit mantissas (measured: every
# channel is a multiple of 2^(e - 9), 2^e above the brightest one; 2000 K's blue 0.05745 reads 0.0625), so a
# channel is within max / 512 of the exact value, and its half floats add ~0.1 %.
def eevee_tolerance(rgb) -> np.ndarray:
    rgb = np.asarray(rgb, dtype=np.float64)
    return rgb.max() / 256.0 + 0.003 * np.abs(rgb) + 1e-6


TEMPERATURE = pytest.mark.skipif(not cases.has("use_temperature"), reason="Temperature and Exposure came in 4.5")


@pytest.fixture
def plane(scene):
    """light_unit_cases' white plane and tiny camera in the Blender units."""
    unit_cases.plane_scene(scene)
    return in_blender_units(scene)


def value(addon, scene) -> np.ndarray:
    return addon.render_image(scene)[..., :3].reshape(-1, 3).mean(axis=0).astype(np.float64)


def white_cases():
    return [c for c in cases.property_cases() if c["material"] == "white"]


@pytest.mark.parametrize("case", white_cases(), ids=lambda c: c["label"])
def test_light_properties_match_eevee(addon, plane, case):
    """Temperature (800 K to 20000 K, and x a colour), Exposure, Diffuse factor, Specular factor on a
    surface without specular, Custom Distance, for points, a sun and a spot: within EEVEE's rounding
    of its numbers, and equal to Blender's rule with Blender's own blackbody colour (float32)."""
    if not cases.available(case):
        pytest.skip(f"this Blender has no {', '.join(case['needs'])}")
    light = cases.add_property_light(plane, case)
    tint = tuple(light.data.temperature_color) if case["props"].get("use_temperature") else (1.0, 1.0, 1.0)
    ours = value(addon, plane)
    assert not addon.last_frame_stats()["warnings"]
    remove_light(light)
    expected = np.array(EEVEE[case["label"]])
    assert np.all(np.abs(ours - expected) <= eevee_tolerance(expected)), (case["label"], ours, expected)
    rule = np.array(cases.property_analytic(case, tint))
    assert np.allclose(ours, rule, rtol=1e-5, atol=1e-7), (ours, rule)


def test_specular_factor_scales_the_highlight_alone(addon, plane):
    """On a black glossy plane EEVEE's value is its specular alone (GGX: not our Blinn-Phong), so what
    it says of the Specular factor is how the highlight scales: 0.5, 2 and 0 of factor 1's, and the
    Diffuse factor leaves it be. Our highlight (the light's Spot and Point > Specular) does the same."""
    cases.set_plane_material(plane, "glossy")
    values = {}
    for case in (c for c in cases.property_cases() if c["material"] == "glossy" and c["kind"] == "POINT"):
        light = cases.add_property_light(plane, case)
        light.data.shaderdemo.local_lights.use_specular = True
        light.data.shaderdemo.local_lights.specular_strength = 1.0
        values[case["label"]] = value(addon, plane)
        remove_light(light)
    one = values["point, glossy, specular 1"]
    assert one.min() > 1.0  # a highlight straight under the light, seen from straight above
    reference = np.array(EEVEE["point, glossy, specular 1"])
    for label, ours in values.items():
        eevee_ratio = np.array(EEVEE[label]) / reference
        assert np.allclose(ours / one, eevee_ratio, atol=0.01), (label, ours / one, eevee_ratio)
    # EEVEE's sun highlight scales the same way; our suns draw no highlight (README: Known limits)
    assert np.allclose(np.array(EEVEE["sun, glossy, specular 0.5"]) / EEVEE["sun, glossy, specular 1"], 0.5,
                       atol=0.01)


def test_diffuse_and_specular_factors_apart_on_the_reference(addon, scene):
    """The float64 references take the factors apart: a sun's diffuse x its factor, a spot's diffuse x
    its Diffuse factor and its highlight x its Specular factor, as the shader does."""
    from shaderdemo_addon.effects.lit import shade_reference
    from shaderdemo_addon.effects.local_lights import local_light_reference
    from shaderdemo_addon.scene.lights import LocalLight, SunLight

    normals = np.array([[0.0, 0.0, 1.0]])
    sun = SunLight("S", np.array([0.0, 0.0, 1.0]), np.ones(3), diffuse_factor=0.25)
    assert np.allclose(shade_reference(normals, 1.0, [sun], [0.0] * 3, saturate=False), 0.25)
    spot = dict(name="P", kind="POINT", position=np.array([0.0, 0.0, 2.0]), axis=np.array([0.0, 0.0, -1.0]),
                color=np.ones(3), radius=1e-3, one_minus_cos_half=3.0, blend_width=0.0, range=-1.0,
                falloff="INVERSE_SQUARE", specular_strength=1.0, specular_hardness=8.0)
    args = (normals, np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))
    diffuse, specular = local_light_reference(*args, LocalLight(**spot))
    scaled = local_light_reference(*args, LocalLight(**spot, diffuse_factor=0.5, specular_factor=3.0))
    assert np.allclose(scaled[0], 0.5 * diffuse) and np.allclose(scaled[1], 3.0 * specular) and specular.min() > 0


@pytest.mark.parametrize("case", cases.shadow_cases(), ids=lambda c: c["label"])
def test_cast_shadow_matches_eevee(addon, plane, case):
    """A blocker between the light and the plane: dark with Cast Shadow on (EEVEE: 0), lit with it off."""
    cases.add_blocker(plane)
    light = cases.add_shadow_light(plane, case)
    ours = np.median(addon.render_image(plane)[..., :3].reshape(-1, 3), axis=0)
    remove_light(light)
    expected = np.array(EEVEE[case["label"]])
    assert np.all(np.abs(ours - expected) <= eevee_tolerance(expected)), (case["label"], ours, expected)
    assert (expected.max() < 1e-3) == case["use_shadow"]


@TEMPERATURE
def test_temperature_through_f12(addon, plane, tmp_path):
    """F12 (bpy.ops.render.render, 32-bit EXR) of the combined case: 3000 K, exposure 1, diffuse 0.5."""
    case = next(c for c in cases.property_cases() if c["label"] == "point, 3000 K, exposure 1, diffuse 0.5")
    light = cases.add_property_light(plane, case)
    image = render_to_exr(plane, tmp_path / "temperature.exr", as_active=True)
    remove_light(light)
    ours = image[..., :3].reshape(-1, 3).mean(axis=0)
    expected = np.array(EEVEE[case["label"]])
    assert np.all(np.abs(ours - expected) <= eevee_tolerance(expected)), (ours, expected)
    assert ours[0] > 1.9 * ours[1] > 5.0 * ours[2]  # warm: not the white 2.81 a light without its temperature gives


@TEMPERATURE
def test_temperature_hard_values(addon, plane):
    """The property's ends (800 K, 20000 K: Blender's range; its blackbody is constant above 12000 K),
    off again; NaN through RNA (Blender's setter lets it in, and its blackbody colour is NaN then): the
    light is not used, with a warning naming it; an ID property of the same name is not the light's
    temperature (Blender reads its own field) and changes nothing."""
    prop = bpy.types.Light.bl_rna.properties["temperature"]
    assert (prop.hard_min, prop.hard_max) == (800.0, 20000.0)
    light = cases.add_property_light(plane, dict(kind="POINT", props={"use_temperature": True}))
    data = light.data
    for kelvin in (800.0, 20000.0):
        data.temperature = kelvin
        assert np.allclose(value(addon, plane), np.array(data.temperature_color) * 2.8144773, rtol=1e-5)
    warm = value(addon, plane)
    data.use_temperature = False
    assert np.allclose(value(addon, plane), 2.8144773, rtol=1e-5)
    data.use_temperature = True
    data["temperature"] = math.nan  # an ID property: not Blender's temperature
    assert np.array_equal(value(addon, plane), warm) and not addon.last_frame_stats()["warnings"]
    del data["temperature"]
    data.temperature = math.nan
    image = addon.render_image(plane)
    stats = addon.last_frame_stats()
    assert np.isfinite(image).all() and np.allclose(image[..., :3], 0.0) and stats["local_lights"] == 0
    assert [w for w in stats["warnings"] if w.startswith(f"light '{light.name}': temperature = nan")
            and w.endswith("the light is not used")], stats["warnings"]
    data.use_temperature = False  # not read while off: the light is used again, with no warning
    assert np.allclose(value(addon, plane), 2.8144773, rtol=1e-5) and not addon.last_frame_stats()["warnings"]


def test_factors_and_exposure_through_rna_nan(addon, plane):
    """NaN through RNA: Exposure 0, the factors 1 (their defaults) used, each named in the warnings."""
    light = cases.add_property_light(plane, dict(kind="POINT", props={}))
    names = ["diffuse_factor", "specular_factor"] + (["exposure"] if cases.has("exposure") else [])
    for name in names:
        saved = getattr(light.data, name)
        setattr(light.data, name, math.nan)
        assert np.allclose(value(addon, plane), 2.8144773, rtol=1e-5), name
        warnings = addon.last_frame_stats()["warnings"]
        assert [w for w in warnings if w.startswith(f"light '{light.name}': {name} = nan")], warnings
        setattr(light.data, name, saved)


def test_what_is_not_drawn_is_named(addon, plane):
    """A shadow's Filter radius, a spot's Square cone: one warning each naming the light and the
    property. At their defaults, or with no shadow drawn, none; a sun's Angle and a spot's Radius are
    drawn (soft shadows: tests/effects/test_soft_shadows.py), never warned."""
    sun = cases.add_property_light(plane, dict(kind="SUN", props={}))
    spot = cases.add_property_light(plane, dict(kind="SPOT", props={}))
    for ob in (sun, spot):
        ob.data.use_shadow = True
    sun.data.angle = sun.data.bl_rna.properties["angle"].default
    value(addon, plane)
    assert not addon.last_frame_stats()["warnings"]
    sun.data.angle = math.radians(5.0)
    spot.data.shadow_soft_size = 0.25
    spot.data.use_square = True
    spot.data.shadow_filter_radius = 3.0
    value(addon, plane)
    warnings = addon.last_frame_stats()["warnings"]
    assert sorted(w.split(" = ")[0] for w in warnings) == sorted([
        f"light '{spot.name}': shadow_filter_radius", f"light '{spot.name}': use_square"]), warnings
    assert all(" is not drawn: " in w for w in warnings)
    for ob in (sun, spot):
        ob.data.use_shadow = False  # no shadow drawn: its softness and filter say nothing
    value(addon, plane)
    assert addon.last_frame_stats()["warnings"] == [w for w in warnings if "use_square" in w]
    for ob in (sun, spot):
        remove_light(ob)
