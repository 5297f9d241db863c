"""Area lights' shadows (the point light's six faces from the light's centre, PCSS soft by the light's
size: effects/shadows) against EEVEE's shadow region (benchmarks/eevee_area_lights.py ->
tests/data/eevee_area_lights.json), and their light in the render passes: light groups, the Shadow pass
and the light's shadow factor, as the other lights'."""

from __future__ import annotations

import json

import numpy as np
import pytest

from helpers import area_light_cases as cases
from helpers import point_shadow_cases
from helpers.exr import layer_passes
from helpers.paths import TESTS
from helpers.renders import f12, multilayer_exr
from helpers.scenes import black_world, in_blender_units, sphere

SHADOW = json.loads((TESTS / "data" / "eevee_area_lights.json").read_text())["shadow"]
SIZE = cases.SHADOW_SIZE


@pytest.fixture
def shadow_scene(scene):
    in_blender_units(scene)
    black_world(scene, "ShadowBlack")
    box, light = cases.shadow_scene(scene)
    return scene, box, light


def test_an_area_light_casts_eevees_shadow(addon, shadow_scene):
    """The box's shadow on the floor: the region within 0.9 intersection over union of EEVEE's (measured
    0.96), the floor dark under the box's centre as in EEVEE (0 there), its light elsewhere unchanged."""
    scene, box, _light = shadow_scene
    with_shadow, without_shadow = point_shadow_cases.render_both(scene, box, addon.render_image)
    region = point_shadow_cases.shadow_region(with_shadow, without_shadow)
    eevee = cases.stored_region(SHADOW["eevee"]["region"])
    assert (region & eevee).sum() / (region | eevee).sum() > 0.9
    assert cases.shadow_centre(with_shadow) < 0.01 * cases.shadow_centre(without_shadow)
    assert cases.shadow_centre(without_shadow) == pytest.approx(SHADOW["eevee"]["centre_unshadowed"], rel=0.02)
    maps = addon.last_frame_stats()
    assert not any("shadow" in w and "ShadowArea" in w for w in maps["warnings"])


def test_its_size_softens_the_shadow(addon, shadow_scene):
    """A penumbra (the floor keeping 10-90 % of its light) several times wider under a 1 m light than under
    a 1 cm one; Cast Shadow off: no shadow."""
    scene, box, light = shadow_scene

    def penumbra() -> int:
        with_shadow, without_shadow = point_shadow_cases.render_both(scene, box, addon.render_image)
        kept = with_shadow[..., :3].mean(-1) / np.maximum(without_shadow[..., :3].mean(-1), 1e-6)
        return int(((kept > 0.1) & (kept < 0.9)).sum())

    soft = penumbra()
    light.data.size = 0.01
    hard = penumbra()
    assert soft > 3 * max(hard, 1)
    light.data.use_shadow = False
    with_shadow, without_shadow = point_shadow_cases.render_both(scene, box, addon.render_image)
    assert np.allclose(with_shadow, without_shadow, atol=1e-6)


def render_passes(scene, tmp_path, **flags) -> dict:
    view_layer = scene.view_layers[0]
    for flag, value in flags.items():
        owner = view_layer.shaderdemo if hasattr(view_layer.shaderdemo, flag) else view_layer
        setattr(owner, flag, value)
    multilayer_exr(scene, tmp_path / "passes.exr")
    f12(scene, view_layer, write_still=True)
    return layer_passes(tmp_path / "passes.exr", view_layer.name)


def test_its_light_goes_to_its_light_group_and_the_shadow_passes(addon, shadow_scene, tmp_path):
    """Over the floor and a glossy sphere, as the other lights' (Shader Demo makes no Diffuse/Glossy Direct
    pass for any light): the light's group pass is Combined (the only light, a black World); the Shadow
    pass and the light's own Shadow_<light> factor are dark under the box and 1 in the open."""
    scene, box, light = shadow_scene
    ball = sphere(scene, "Ball", radius=0.4, segments=32, rings=16)
    ball.location = (1.2, 0.8, 0.4)
    view_layer = scene.view_layers[0]
    view_layer.lightgroups.add(name="key")
    light.lightgroup = "key"
    passes = render_passes(scene, tmp_path, use_pass_shadow=True, use_pass_shadow_factors=True)
    combined = passes["Combined"][..., :3]
    assert combined.max() > 1.0
    assert np.abs(passes["Combined_key"] - combined).max() < 1e-3 * combined.max()
    for name in ("Shadow", f"Shadow_{light.name}"):
        shadow = passes[name][..., 0]
        assert shadow[SIZE // 2, SIZE // 2] < 0.02 and shadow[2, 2] == pytest.approx(1.0, abs=1e-3), name
