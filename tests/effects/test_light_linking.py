"""Light linking as Blender defines it (scene/light_linking.py): a light's receiver collection decides
which objects it lights (included, excluded, through child collections, an empty collection), its
blocker collection which objects cast its shadow, for suns, spots and points (their six-face maps too),
on Lit and Cel surfaces, against EEVEE's numbers of benchmarks/eevee_light_properties.py (also through
F12 and the viewport);
an unlinked light is exactly as if it were not there for that object, at any of the 32 sun and 16
spot/point slots, and an area light likewise; instances follow the object they instance; a light no blocker reaches draws no map."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers import light_property_cases as cases
from helpers.scenes import in_blender_units, remove_light
from helpers.renders import render_to_exr
from helpers.viewport import Viewport

# EEVEE's mean rgb at each probe of every linking case of light_property_cases.py (8x8, 1 sample).
EEVEE = {  # benchmarks/eevee_light_properties.py on Blender 5.0.1, llvmpipe (run once; EEVEE is not run here)
    'sun, receivers: no collection @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: no collection @ box': (0.955078, 0.955078, 0.955078),
    'spot, receivers: no collection @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: no collection @ box': (2.55566, 2.55566, 2.55566),
    'point, receivers: no collection @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: no collection @ box': (2.55566, 2.55566, 2.55566),
    'sun, receivers: empty collection @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: empty collection @ box': (0.955078, 0.955078, 0.955078),
    'spot, receivers: empty collection @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: empty collection @ box': (2.55566, 2.55566, 2.55566),
    'point, receivers: empty collection @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: empty collection @ box': (2.55566, 2.55566, 2.55566),
    'sun, receivers: floor included @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: floor included @ box': (0, 0, 0),
    'spot, receivers: floor included @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: floor included @ box': (0, 0, 0),
    'point, receivers: floor included @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: floor included @ box': (0, 0, 0),
    'sun, receivers: box excluded @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: box excluded @ box': (0, 0, 0),
    'spot, receivers: box excluded @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: box excluded @ box': (0, 0, 0),
    'point, receivers: box excluded @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: box excluded @ box': (0, 0, 0),
    'sun, receivers: box included, floor excluded @ floor': (0, 0, 0),
    'sun, receivers: box included, floor excluded @ box': (0.955078, 0.955078, 0.955078),
    'spot, receivers: box included, floor excluded @ floor': (0, 0, 0),
    'spot, receivers: box included, floor excluded @ box': (2.55566, 2.55566, 2.55566),
    'point, receivers: box included, floor excluded @ floor': (0, 0, 0),
    'point, receivers: box included, floor excluded @ box': (2.55566, 2.55566, 2.55566),
    'sun, receivers: box in an excluded child collection @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: box in an excluded child collection @ box': (0, 0, 0),
    'spot, receivers: box in an excluded child collection @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: box in an excluded child collection @ box': (0, 0, 0),
    'point, receivers: box in an excluded child collection @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: box in an excluded child collection @ box': (0, 0, 0),
    'sun, receivers: box in an included child collection, excluded itself @ floor': (0.955078, 0.955078, 0.955078),
    'sun, receivers: box in an included child collection, excluded itself @ box': (0, 0, 0),
    'spot, receivers: box in an included child collection, excluded itself @ floor': (2.8125, 2.8125, 2.8125),
    'spot, receivers: box in an included child collection, excluded itself @ box': (0, 0, 0),
    'point, receivers: box in an included child collection, excluded itself @ floor': (2.8125, 2.8125, 2.8125),
    'point, receivers: box in an included child collection, excluded itself @ box': (0, 0, 0),
    'sun, blockers: no collection @ floor': (0, 0, 0),
    'sun, blockers: no collection @ box': (0.955078, 0.955078, 0.955078),
    'spot, blockers: no collection @ floor': (0, 0, 0),
    'spot, blockers: no collection @ box': (2.55566, 2.55566, 2.55566),
    'sun, blockers: empty collection @ floor': (0, 0, 0),
    'sun, blockers: empty collection @ box': (0.955078, 0.955078, 0.955078),
    'spot, blockers: empty collection @ floor': (0, 0, 0),
    'spot, blockers: empty collection @ box': (2.55566, 2.55566, 2.55566),
    'sun, blockers: floor included @ floor': (0.955078, 0.955078, 0.955078),
    'sun, blockers: floor included @ box': (0.955078, 0.955078, 0.955078),
    'spot, blockers: floor included @ floor': (2.8125, 2.8125, 2.8125),
    'spot, blockers: floor included @ box': (2.55566, 2.55566, 2.55566),
    'sun, blockers: blocker excluded @ floor': (0.955078, 0.955078, 0.955078),
    'sun, blockers: blocker excluded @ box': (0.955078, 0.955078, 0.955078),
    'spot, blockers: blocker excluded @ floor': (2.8125, 2.8125, 2.8125),
    'spot, blockers: blocker excluded @ box': (2.55566, 2.55566, 2.55566),
    'sun, blockers: blocker included @ floor': (0, 0, 0),
    'sun, blockers: blocker included @ box': (0.955078, 0.955078, 0.955078),
    'spot, blockers: blocker included @ floor': (0, 0, 0),
    'spot, blockers: blocker included @ box': (2.55566, 2.55566, 2.55566),
    'point, blockers: no collection @ floor': (0, 0, 0),
    'point, blockers: no collection @ box': (2.55566, 2.55566, 2.55566),
    'point, blockers: empty collection @ floor': (0, 0, 0),
    'point, blockers: empty collection @ box': (2.55566, 2.55566, 2.55566),
    'point, blockers: floor included @ floor': (2.8125, 2.8125, 2.8125),
    'point, blockers: floor included @ box': (2.55566, 2.55566, 2.55566),
    'point, blockers: blocker excluded @ floor': (2.8125, 2.8125, 2.8125),
    'point, blockers: blocker excluded @ box': (2.55566, 2.55566, 2.55566),
    'point, blockers: blocker included @ floor': (0, 0, 0),
    'point, blockers: blocker included @ box': (2.55566, 2.55566, 2.55566),
}
# A lit probe within 1 % of EEVEE (EEVEE rounds: half floats, one exponent for the three channels); a
# dark one at most 1e-6 (EEVEE: 0). Ours is the probe's median: a sun's single map fitted to a 1 cm view
# leaves its last texel column partly lit (an existing edge of the cascade fit, not light linking's).
RELATIVE = 0.01


@pytest.fixture
def linking(scene):
    """light_property_cases' floor, box and (hidden) blocker, in the Blender units."""
    cases.linking_scene(scene)
    return in_blender_units(scene)


def probe(addon, scene, where: str) -> np.ndarray:
    cases.look_at(scene, where)
    return np.median(addon.render_image(scene)[..., :3].reshape(-1, 3), axis=0).astype(np.float64)


def check(ours, label: str, lit: bool) -> None:
    expected = np.array(EEVEE[label])
    assert (expected.max() > 0.1) == lit, (label, expected)  # EEVEE says what Blender's rule says
    if lit:
        assert np.allclose(ours, expected, rtol=RELATIVE), (label, ours, expected)
    else:
        assert ours.max() <= 1e-6, (label, ours)


RUNS = [(case, kind) for case in cases.linking_cases() for kind in case["kinds"]]


@pytest.mark.parametrize("case,kind", RUNS, ids=[c["labels"][k] for c, k in RUNS])
def test_linking_matches_eevee(addon, linking, case, kind):
    """Receivers: no collection and an empty one light both; the floor included lights the floor only;
    the box excluded, or in an excluded child collection, or excluded itself inside an included child,
    leaves it dark; the box included and the floor excluded the reverse. Blockers: the blocker shadows
    the floor with no collection, an empty one or itself included, not when it is excluded or only the
    floor is included."""
    light = cases.add_linking_light(linking, kind, case["side"])
    made = cases.set_links(linking, light, case["side"], case["links"])
    for where in ("floor", "box"):
        check(probe(addon, linking, where), f"{case['labels'][kind]} @ {where}", cases.expected_lit(case, where))
    remove_light(light)
    cases.remove_links(made)


def test_receivers_and_blockers_through_f12(addon, linking, tmp_path):
    """F12 (bpy.ops.render.render, 32-bit EXR): a sun whose receivers hold the floor alone leaves the box
    dark (EEVEE 0.0; 0.955 without linking) and a spot whose blockers exclude the blocker lights the floor."""
    sun = cases.add_linking_light(linking, "SUN", "receiver")
    made = cases.set_links(linking, sun, "receiver", {"UnitsPlane": "INCLUDE"})
    for where in ("box", "floor"):
        label = f"sun, receivers: floor included @ {where}"
        cases.look_at(linking, where)
        image = render_to_exr(linking, tmp_path / f"{where}.exr", as_active=True)
        check(np.median(image[..., :3].reshape(-1, 3), axis=0), label, where == "floor")
    remove_light(sun)
    cases.remove_links(made)
    spot = cases.add_linking_light(linking, "SPOT", "blocker")
    made = cases.set_links(linking, spot, "blocker", {"Blocker": "EXCLUDE"})
    cases.look_at(linking, "floor")
    image = render_to_exr(linking, tmp_path / "blocker.exr", as_active=True)
    check(np.median(image[..., :3].reshape(-1, 3), axis=0), "spot, blockers: blocker excluded @ floor", True)
    remove_light(spot)
    cases.remove_links(made)


def sun_above(scene, name: str, strength: float):
    light = cases.add_property_light(scene, dict(kind="SUN", props={}))
    light.name, light.data.energy, light.data.use_shadow = name, strength, False
    return light


def point_above(scene, name: str, power: float, x: float):
    light = cases.add_property_light(scene, dict(kind="POINT", props={}))
    light.name, light.data.energy, light.data.use_shadow = name, power, False
    light.location.x = x
    return light


def test_an_unlinked_light_is_as_if_absent_in_every_slot(addon, linking):
    """20 suns and 16 point lights; the box excluded from suns 3 and 17 (both halves of the suns' bits)
    and points 0 and 15: at the box the frame equals the frame without those four lights, at the floor
    the frame with all of them; the other lights still light the box."""
    suns = [sun_above(linking, f"Sun{i:02d}", 0.05 + 0.01 * i) for i in range(20)]
    points = [point_above(linking, f"Point{i:02d}", 20.0 + 5 * i, -1.0 + 0.2 * i) for i in range(16)]
    unlinked = [suns[3], suns[17], points[0], points[15]]
    everything = {where: probe(addon, linking, where) for where in ("floor", "box")}
    made = []
    for light in unlinked:
        made += cases.set_links(linking, light, "receiver", {"LinkBox": "EXCLUDE"})
    linked = {where: probe(addon, linking, where) for where in ("floor", "box")}
    stats = addon.last_frame_stats()
    assert (stats["suns"], stats["local_lights"]) == (20, 16)
    for light in unlinked:
        light.hide_render = True
    without = probe(addon, linking, "box")
    assert np.allclose(linked["floor"], everything["floor"], rtol=1e-6)
    assert np.allclose(linked["box"], without, rtol=1e-6)
    assert 0.5 * everything["box"].min() < linked["box"].min() < everything["box"].min() - 0.05
    cases.remove_links(made)
    for light in suns + points:
        remove_light(light)


def area_above(scene, name: str, power: float, x: float):
    light = point_above(scene, name, power, x)
    light.data.type, light.data.shape, light.data.size = "AREA", "SQUARE", 0.5
    light.data.energy = power
    return light


def test_an_unlinked_area_light_is_as_if_absent(addon, linking):
    """A point light and two area lights after it (the area lights' own bits, light_links.w); the box
    excluded from the second area light: at the box the frame equals the frame without it, at the floor
    the frame with it; the first still lights the box."""
    point = point_above(linking, "Point", 200.0, -0.5)
    areas = [area_above(linking, f"Area{i}", 300.0 + 200.0 * i, 0.5 * i) for i in range(2)]
    everything = {where: probe(addon, linking, where) for where in ("floor", "box")}
    made = cases.set_links(linking, areas[1], "receiver", {"LinkBox": "EXCLUDE"})
    linked = {where: probe(addon, linking, where) for where in ("floor", "box")}
    assert addon.last_frame_stats()["local_lights"] == 3
    areas[1].hide_render = True
    without = probe(addon, linking, "box")
    assert np.allclose(linked["floor"], everything["floor"], rtol=1e-6)
    assert np.allclose(linked["box"], without, rtol=1e-6)
    assert linked["box"].min() < everything["box"].min() - 0.05  # the second area light lit the box before
    areas[1].hide_render = False
    areas[0].hide_render = point.hide_render = True
    assert probe(addon, linking, "box").max() <= 1e-6  # the second alone: nothing on the box
    cases.remove_links(made)
    for light in [point, *areas]:
        remove_light(light)


def test_cel_surfaces_follow_their_links(addon, linking):
    """A Cel box the only light does not link to shows its lowest band, as with no light at all; linked,
    its top is in the brightest band."""
    box = linking.objects["LinkBox"]
    box.shaderdemo.shading_model = "CEL"
    sun = sun_above(linking, "CelSun", 3.0)
    lit = probe(addon, linking, "box")
    made = cases.set_links(linking, sun, "receiver", {"UnitsPlane": "INCLUDE"})
    unlinked = probe(addon, linking, "box")
    sun.hide_render = True
    dark = probe(addon, linking, "box")
    assert np.allclose(unlinked, dark, atol=1e-6) and lit.min() > 3 * unlinked.max() > 0
    assert probe(addon, linking, "floor").max() == 0.0  # (hidden: nothing lights the floor)
    sun.hide_render = False
    assert probe(addon, linking, "floor").min() > 0.9  # the floor, included, is lit
    remove_light(sun)
    cases.remove_links(made)


def test_instances_follow_the_object_they_instance(addon, linking):
    """A collection instance of the box above the floor's probe: excluding the box (the instanced object)
    leaves the instance dark too, as Blender links an instance by the object it instances."""
    source = bpy.data.collections.new("BoxSource")
    source.objects.link(linking.objects["LinkBox"])
    instance = bpy.data.objects.new("BoxInstance", None)
    instance.instance_type, instance.instance_collection = "COLLECTION", source
    instance.location = (-cases.PROBE["box"][0], 0.0, 0.0)  # the box's copy lands on the floor's probe
    linking.collection.objects.link(instance)
    sun = sun_above(linking, "InstanceSun", 3.0)
    assert probe(addon, linking, "floor").min() > 0.9  # the instance's top, lit
    made = cases.set_links(linking, sun, "receiver", {"LinkBox": "EXCLUDE"})
    assert probe(addon, linking, "floor").max() <= 1e-6
    assert addon.last_frame_stats()["objects"] >= 3
    remove_light(sun)
    cases.remove_links(made)
    bpy.data.objects.remove(instance)
    bpy.data.collections.remove(source)


def test_no_blocker_no_map_and_the_viewport_follows(addon, linking):
    """A spot whose blockers exclude every caster draws no shadow map at all (nothing to draw into it);
    the Rendered viewport shows a link change at its next redraw."""
    spot = cases.add_linking_light(linking, "SPOT", "blocker")
    cases.look_at(linking, "floor")
    viewport = Viewport(linking, 8, 8)
    try:
        shadowed = np.median(viewport.draw()[..., :3].reshape(-1, 3), axis=0)
        made = cases.set_links(linking, spot, "blocker", {name: "EXCLUDE" for name in ("Blocker", "LinkBox",
                                                                                     "UnitsPlane")})
        lit = np.median(viewport.draw()[..., :3].reshape(-1, 3), axis=0)
        assert shadowed.max() <= 1e-6 and lit.min() > 2.0
        probe(addon, linking, "floor")
        assert addon.last_frame_stats()["shadow_maps"] == []
    finally:
        viewport.free()
    remove_light(spot)
    cases.remove_links(made)
