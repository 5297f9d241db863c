"""Alpha in the shadow pass (effects/shadows/alpha_casters.py): a card whose material has alpha casts as
EEVEE's does (benchmarks/eevee_soft_shadows.py, held in tests/data/eevee_soft_shadows.json): an alpha
checker its holes, a constant alpha of 0.5 Dithered or Blended half its light (a dithered cut over the
render samples), the whole card with Transparent Shadows off; only such a material's batches take the
caster shader with UVs and the image, and a dithered map is drawn again each sample."""

from __future__ import annotations

import json

import bpy
import pytest
from helpers import alpha_shadow_cases as cases
from helpers.paths import DATA
from helpers.renders import render_to_exr
from helpers.scenes import in_blender_units

TOLERANCE = 0.06  # of the floor's visibility (EEVEE's own dither over its samples: about 0.02)


def visibility(addon, scene, tmp_path, name, samples=8):
    in_blender_units(scene)
    scene.shaderdemo.sampling.render_samples = samples
    card = cases.build(scene, name)
    count = iter(range(100))
    return cases.visibility(lambda s: render_to_exr(s, tmp_path / f"f12_{next(count)}.exr"), scene, card), card


@pytest.mark.parametrize("name", list(cases.CASES))
def test_a_card_with_alpha_shadows_the_floor_as_eevee(addon, scene, tmp_path, name):
    addon.render.renderer.get_renderer().shaders.clear()  # what this frame compiles
    ours, _card = visibility(addon, scene, tmp_path, name)
    expected = json.loads((DATA / "eevee_soft_shadows.json").read_text())["alpha"][name]
    assert ours == pytest.approx(expected, abs=TOLERANCE)
    stats = addon.last_frame_stats()
    assert stats["warnings"] == []
    compiled = addon.render.renderer.get_renderer().shaders.compiled_names
    assert ("shadow_depth_alpha" in compiled) == cases.CASES[name][2]


def test_an_opaque_caster_keeps_the_depth_only_shader_and_a_map_drawn_once(addon, scene, tmp_path):
    addon.render.renderer.get_renderer().shaders.clear()
    _ours, card = visibility(addon, scene, tmp_path, "half dithered", samples=4)
    assert "shadow_depth:Sun" in addon.last_frame_stats()["passes"]
    principled = card.data.materials[0].node_tree.nodes["Principled BSDF"]
    principled.inputs["Alpha"].default_value = 1.0  # opaque: the depth-only caster, the map re-used
    count = iter(range(100))
    for _ in range(2):
        render_to_exr(scene, tmp_path / f"again_{next(count)}.exr")
    stats = addon.last_frame_stats()
    assert not stats["shadow_maps"][0]["rendered"]


def test_a_dithered_shadow_converges_over_the_samples(addon, scene, tmp_path):
    """One sample: a single dithered cut, near the alpha; 16: within a few hundredths of it."""
    one, _ = visibility(addon, scene, tmp_path, "half dithered", samples=1)
    assert 0.3 < one < 0.7
    bpy.data.batch_remove(list(scene.objects))  # the next case's objects keep their names
    many, _ = visibility(addon, scene, tmp_path, "half dithered", samples=16)
    assert many == pytest.approx(0.5, abs=0.03)
    # a map drawn again each sample: later samples shade every pixel (none reuses the first sample's shadow)
    render_to_exr(scene, tmp_path / "with_the_card.exr")
    assert "drawn again each sample" in str(addon.last_frame_stats()["sparse_samples"]["full"])
