"""Principled BSDF shading on Lit surfaces in the Blender light units (effects/lit: principled_lib.glsl,
bsdf.py, principled_reference.py): GGX highlights of suns, spot and point lights and the World's
reflection, metallic and dielectric layers, against the float64 reference and EEVEE's numbers
(benchmarks/eevee_principled.py -> tests/data/eevee_principled.json); the hard values; and what a scene
without Principled materials compiles (nothing more)."""

from __future__ import annotations

import json
from dataclasses import replace

import bpy
import numpy as np
import pytest

from helpers import principled_cases as cases
from helpers.paths import TESTS
from helpers.renders import render_to_exr
from helpers.scenes import remove_light

from shaderdemo_addon.effects.lit import bsdf as table
from shaderdemo_addon.scene.principled import DEFAULT_SURFACE, Bsdf

EEVEE = json.loads((TESTS / "data" / "eevee_principled.json").read_text())
EEVEE_ROWS = {row["label"]: row for row in EEVEE["rows"]}
EEVEE_TOLERANCE = 0.02  # ours / EEVEE of the disc's mean, per channel (known_off: the cases it is not)


@pytest.fixture
def sphere_scene(scene):
    ob = cases.build(scene)
    scene.shaderdemo.sampling.render_samples = 1  # the reference is per pixel centre
    return scene, ob


def lit_case(scene, ob, label: str, **inputs):
    case = next(c for c in cases.cases() if c["label"] == label)
    return case, cases.set_case(scene, ob, case, **inputs)


@pytest.mark.parametrize("label", [c["label"] for c in cases.cases() if c["roughness"] > 0.0])
def test_gpu_matches_the_float64_reference(addon, sphere_scene, label):
    """Per pixel of the sphere's inner disc: the World alone to 5e-4 (one lookup of the table); a light's
    highlight to 4e-3 on average and 3e-2 at 99 % of the pixels (the mesh's 128 x 64 facets' normals
    against the exact sphere's move the sharpest highlights by a fraction of a pixel)."""
    scene, ob = sphere_scene
    case, light = lit_case(scene, ob, label)
    image = addon.render_image(scene)[..., :3]
    reference = cases.reference(scene)
    inner, _, _ = cases.discs()
    error = np.abs(image - reference)[inner]
    assert np.isfinite(image).all()
    if case["kind"] == "WORLD":
        assert error.max() < 5e-4
    else:
        assert error.mean() < 4e-3 and np.percentile(error, 99) < 3e-2
        remove_light(light)


def known_off(case: dict) -> tuple[str, tuple]:
    """Why a case is not within 2 % of EEVEE and the ratio (ours / EEVEE of the disc's mean) measured,
    ('', ()) when it is (docs/manual.md, "Principled shading")."""
    if case.get("transmission"):
        return ("EEVEE's refraction table lets ~6 % less of the World through the glass than what its "
                "reflection leaves; a sun's highlight on glass is 0.01", (1.0, 1.2))
    if case["roughness"] == 0.0 and case["kind"] != "WORLD":
        return "a mirror's image of the light is under a pixel here", ()
    if case["metallic"] == 1.0 and case["roughness"] == 0.5 and case["kind"] != "WORLD":
        return "EEVEE's LTC lobe loses its part below the horizon at grazing angles", (1.0, 1.12)
    if case["metallic"] == 1.0 and case["roughness"] == 1.0:
        return ("our split sum's albedo at roughness 1 is below EEVEE's table's, so its multiple scattering "
                "lifts a gold's green and blue more (up to 6 %)", (0.99, 1.06))
    return "", ()


@pytest.mark.parametrize("label", list(EEVEE_ROWS))
def test_f12_matches_eevee(addon, sphere_scene, tmp_path, label):
    """F12 (write_still) of the sweep against EEVEE's stored numbers: within 2 %; the cases known_off
    names within 2 % of what we drew beside EEVEE then, and their ratio to EEVEE within its bounds."""
    scene, ob = sphere_scene
    scene.shaderdemo.sampling.property_unset("render_samples")  # the benchmark's: the default
    row = EEVEE_ROWS[label]
    light = cases.set_case(scene, ob, row["case"])
    disc, _ = cases.means(render_to_exr(scene, tmp_path / "principled.exr"))
    eevee = np.array(row["eevee"][0])
    why, bounds = known_off(row["case"])
    if not why:
        assert np.allclose(disc, eevee, rtol=EEVEE_TOLERANCE, atol=1e-3), (disc, eevee)
    else:
        assert np.allclose(disc, row["ours"][0], rtol=0.02, atol=1e-3), (disc, row["ours"][0])
        if bounds:
            assert bounds[0] < np.mean(disc) / np.mean(eevee) < bounds[1], why
    if light is not None:
        remove_light(light)


HARD = {
    "roughness 0": dict(Roughness=0.0),
    "roughness 1": dict(Roughness=1.0),
    "metallic 1, roughness 0": dict(Metallic=1.0, Roughness=0.0),
    "IOR 1": dict(IOR=1.0),
    "IOR huge": dict(IOR=1.0e9),
    "IOR tiny": dict(IOR=0.0),
    "specular level 0": {"Specular IOR Level": 0.0},
    "specular level huge": {"Specular IOR Level": 1.0e6},
    "tint huge": {"Specular Tint": (1e30, 0.0, 1.0, 1.0)},
    "NaN roughness": dict(Roughness=float("nan")),
    "glass": {"Transmission Weight": 1.0, "Roughness": 0.0},
}


@pytest.mark.parametrize("name", list(HARD))
@pytest.mark.parametrize("kind", ["SUN", "POINT", "WORLD"])
def test_hard_values_stay_finite_and_follow_the_reference(addon, sphere_scene, name, kind):
    """Roughness 0 and 1, metallic, IOR 1 / huge / 0, specular level 0 / huge, a huge tint, a NaN input,
    glass; the sphere's silhouette gives N.V -> 0, its terminator N.L -> 0: no NaN or Inf anywhere, and the
    disc's mean follows the reference (the mirror cases' sub-pixel highlights aside)."""
    scene, ob = sphere_scene
    case = dict(kind=kind, metallic=0.0, roughness=0.5)
    light = cases.set_case(scene, ob, case)
    node = cases.principled_node(ob)
    for key, value in HARD[name].items():
        node.inputs[key].default_value = value
    image = addon.render_image(scene)
    assert np.isfinite(image).all() and image.min() >= 0.0
    reference = cases.reference(scene)
    assert np.isfinite(reference).all()
    inner, _, _ = cases.discs()
    mirror = kind != "WORLD" and node.inputs["Roughness"].default_value == 0.0
    statistic = np.median if mirror else np.mean  # a mirror's sub-pixel image of the light: a few pixels
    assert np.allclose(statistic(image[..., :3][inner], axis=0), statistic(reference[inner], axis=0),
                       rtol=0.01, atol=2e-3)
    if light is not None:
        remove_light(light)


def test_the_closure_weights_at_their_limits():
    """The float64 model alone: IOR 1 or Specular IOR Level 0 reflects nothing (the diffuse is the base
    colour); metallic 1 has no diffuse; reflectance + diffuse weight never exceed 1 for a white base; the
    table's albedo is 1 for a mirror and falls with roughness, finite at N.V -> 0."""
    cos = np.array([1e-6, 0.01, 0.5, 1.0])
    white = (1.0, 1.0, 1.0)
    for bsdf in (Bsdf(ior=1.0), Bsdf(specular_level=0.0)):
        diffuse, reflection, _ = table.closures(white, bsdf, cos)
        assert np.allclose(reflection, 0.0) and np.allclose(diffuse, 1.0)
    diffuse, reflection, _ = table.closures(white, Bsdf(metallic=1.0, roughness=0.3), cos)
    assert np.allclose(diffuse, 0.0) and (reflection <= 1.0 + 1e-6).all() and (reflection > 0.5).all()
    for roughness in (0.0, 0.5, 1.0):
        diffuse, reflection, _ = table.closures(white, replace(DEFAULT_SURFACE, roughness=roughness), cos)
        assert (diffuse + reflection <= 1.0 + 1e-6).all()
    albedo = table.lut()[..., 3]
    assert np.isfinite(table.lut()).all() and abs(albedo[0, 0] - 1.0) < 1e-3
    assert (np.diff(albedo[0]) <= 1e-6).all()  # at N.V = 1 the albedo falls with roughness
    assert 0.0 < albedo[-1].min() and albedo.max() <= 1.0 + 1e-6


def test_a_scene_without_principled_materials_compiles_nothing_more(addon, scene):
    """Original units (the demo scenes'), or a Diffuse BSDF in the Blender units: no variant compiles the
    Principled shading; a Principled material in the Blender units does."""
    from shaderdemo_addon.render.renderer import last_frame_stats

    ob = cases.build(scene)
    cases.set_case(scene, ob, dict(kind="WORLD", metallic=1.0, roughness=0.3))
    addon.render_image(scene)
    assert last_frame_stats()["slot_fillers"].get("shading") == ["lit"]  # the effect filling the slot
    scene.shaderdemo.light_units = "ORIGINAL"
    addon.render_image(scene)
    stats = last_frame_stats()
    assert "shading" not in stats["slot_fillers"]
    named = f"material '{ob.active_material.name}'"
    assert any(named in w and "Light Units are Original" in w for w in stats["warnings"])
    scene.shaderdemo.light_units = "BLENDER"
    material = ob.active_material
    tree = material.node_tree
    diffuse = tree.nodes.new("ShaderNodeBsdfDiffuse")
    output = next(n for n in tree.nodes if n.type == "OUTPUT_MATERIAL")
    tree.links.new(diffuse.outputs[0], output.inputs["Surface"])
    addon.render_image(scene)
    assert "shading" not in last_frame_stats()["slot_fillers"]


def test_the_original_units_keep_lambert(addon, sphere_scene):
    """A metallic Principled sphere in the Original units is drawn as before (the demo program's Lambert:
    base x clamp(ambient + N.L x colour)), with the warning naming what it loses."""
    from shaderdemo_addon.effects.lit import shade_reference
    from shaderdemo_addon.render.renderer import last_frame_stats

    scene, ob = sphere_scene
    scene.shaderdemo.light_units = "ORIGINAL"
    light = cases.set_case(scene, ob, dict(kind="SUN", metallic=1.0, roughness=0.2))
    image = addon.render_image(scene)[..., :3]
    snapshot = cases.snapshot_of(scene)
    inner, _, normals = cases.discs()
    expected = shade_reference(normals, np.array(cases.GOLD[:3]), snapshot.suns, snapshot.values.ambient)
    error = np.abs(image - expected)[inner]  # the mesh's interpolated normals against the exact sphere's
    assert error.mean() < 5e-4 and error.max() < 1e-2
    named = f"material '{ob.active_material.name}'"
    assert any(named in w and "Light Units are Original" in w for w in last_frame_stats()["warnings"])
    remove_light(light)
