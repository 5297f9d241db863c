"""The light-property and light-linking cases: what a light says besides its colour and power
(Temperature, Exposure, Diffuse and Specular factors, Cast Shadow, Custom Distance) and what its
receiver and blocker collections say (Object > Light Linking).

Shared by benchmarks/eevee_light_properties.py (which renders them with EEVEE once and prints the
numbers) and tests/scene/test_light_properties.py, tests/effects/test_light_linking.py (which hold
those numbers and render the same scenes with our engine). Every case is measured the way
light_unit_cases.py measures: a tiny orthographic camera straight above one point, the mean of its
8x8 pixels.
"""

from __future__ import annotations

import math

import bmesh
import bpy
from . import light_unit_cases as units

HEIGHT = 3.0  # m: the spot and point lights above the measured point
POWER, SUN_STRENGTH = 1000.0, 3.0
PROBE = {"floor": (0.0, 0.0), "box": (1.5, 0.0)}  # where each linking camera looks (x, y)
BOX_SIZE = 0.5  # the linked cube, its top at z = BOX_SIZE, lit straight from above by the sun
BLOCKER_Z = 1.5  # the shadow caster above the floor's probe (the camera sits at z = 1, below it)
LINK_SPOT_DEGREES = 120.0  # wide enough to light the floor's probe and the box's top


def has(name: str) -> bool:
    """Whether this Blender's lights have property `name` (Temperature and Exposure came in 4.5)."""
    return name in bpy.types.Light.bl_rna.properties


# --- light properties on the white plane (light_unit_cases.plane_scene) ---------------------------------

def property_cases() -> list[dict]:
    """Each case: kind (SUN, SPOT, POINT), the light's `props` (Blender property -> value), `label`,
    `needs` (the properties it needs this Blender to have) and `material` ('white': diffuse only;
    'glossy': a black Principled BSDF, roughness 0.4, so the value is the specular alone)."""
    out = []

    def add(kind, label, props, material="white"):
        needs = tuple(name for name in props if name in {"use_temperature", "temperature", "exposure"})
        out.append(dict(kind=kind, label=label, props=props, material=material, needs=needs))

    add("POINT", "point, plain", {})
    for temperature in (800.0, 1000.0, 2000.0, 4000.0, 6500.0, 12000.0, 20000.0):
        add("POINT", f"point, {temperature:g} K", {"use_temperature": True, "temperature": temperature})
    add("POINT", "point, 2000 K off", {"use_temperature": False, "temperature": 2000.0})
    add("POINT", "point, 2000 K x colour", {"use_temperature": True, "temperature": 2000.0,
                                             "color": (0.5, 0.8, 1.0)})
    for exposure in (-2.0, 1.0, 3.5):
        add("POINT", f"point, exposure {exposure:g}", {"exposure": exposure})
    for factor in (0.0, 0.25, 2.5):
        add("POINT", f"point, diffuse {factor:g}", {"diffuse_factor": factor})
    add("POINT", "point, specular 0", {"specular_factor": 0.0})  # the white plane has no specular: unchanged
    add("POINT", "point, 3000 K, exposure 1, diffuse 0.5", {"use_temperature": True, "temperature": 3000.0,
                                                            "exposure": 1.0, "diffuse_factor": 0.5})
    add("SUN", "sun, plain", {})
    add("SUN", "sun, 2000 K, exposure 1, diffuse 0.25", {"use_temperature": True, "temperature": 2000.0,
                                                         "exposure": 1.0, "diffuse_factor": 0.25})
    add("SPOT", "spot, plain", {})
    add("SPOT", "spot, 4000 K, exposure -1, diffuse 0.5", {"use_temperature": True, "temperature": 4000.0,
                                                           "exposure": -1.0, "diffuse_factor": 0.5})
    add("POINT", "point, custom distance 4 m", {"use_custom_distance": True, "cutoff_distance": 4.0})
    add("POINT", "point, custom distance 2.5 m", {"use_custom_distance": True, "cutoff_distance": 2.5})
    for factor in (1.0, 0.5, 2.0, 0.0):
        add("POINT", f"point, glossy, specular {factor:g}", {"specular_factor": factor}, "glossy")
    add("POINT", "point, glossy, diffuse 0", {"diffuse_factor": 0.0}, "glossy")
    add("SUN", "sun, glossy, specular 1", {"specular_factor": 1.0}, "glossy")
    add("SUN", "sun, glossy, specular 0.5", {"specular_factor": 0.5}, "glossy")
    return out


def available(case: dict) -> bool:
    return all(has(name) for name in case["needs"])


def set_plane_material(scene, kind: str) -> None:
    """The plane's material: 'white' (light_unit_cases: diffuse, no specular) or 'glossy' (black
    base colour, roughness 0.4, Specular IOR Level 0.5: EEVEE's value is its specular alone)."""
    principled = scene.objects["UnitsPlane"].active_material.node_tree.nodes["Principled BSDF"]
    glossy = kind == "glossy"
    principled.inputs["Base Color"].default_value = (0.0, 0.0, 0.0, 1.0) if glossy else (1.0, 1.0, 1.0, 1.0)
    principled.inputs["Roughness"].default_value = 0.4 if glossy else 1.0
    principled.inputs["Specular IOR Level"].default_value = 0.5 if glossy else 0.0


def add_property_light(scene, case: dict):
    """The case's light straight above the plane's origin (a sun from straight above), its properties
    set; specular_factor 1 unless the case says (light_unit_cases sets it 0), no shadow."""
    ob = units.add_light(scene, dict(kind=case["kind"], energy=SUN_STRENGTH if case["kind"] == "SUN" else POWER,
                                     distance=HEIGHT, incidence=0.0, off_axis=0.0))
    light = ob.data
    light.specular_factor = 1.0
    if case["kind"] == "SUN":
        light.angle = 0.0
    light.shadow_soft_size = 0.0
    for name, value in case["props"].items():
        setattr(light, name, value)
    return ob


def property_analytic(case: dict, tint=(1.0, 1.0, 1.0)) -> tuple[float, float, float] | None:
    """Blender's units times what the properties say, for the white plane (None: glossy, EEVEE's GGX
    is not ours): colour x `tint` (the light's blackbody colour, Blender's Light.temperature_color) x
    2^exposure x diffuse factor x the light's irradiance."""
    if case["material"] != "white":
        return None
    props = case["props"]
    if case["kind"] == "SUN":
        base = SUN_STRENGTH / math.pi
    else:
        base = POWER / (4 * math.pi**2 * HEIGHT**2)
    if props.get("use_custom_distance"):
        x = min(HEIGHT / props["cutoff_distance"], 1.0)
        base *= (1.0 - x**4) ** 2  # EEVEE's influence window, and ours
    scale = base * 2.0 ** props.get("exposure", 0.0) * props.get("diffuse_factor", 1.0)
    return tuple(scale * c * t for c, t in zip(props.get("color", (1.0, 1.0, 1.0)), tint))


# --- Cast Shadow: a blocker between the light and the plane's origin --------------------------------------

def shadow_cases() -> list[dict]:
    return [dict(kind=kind, use_shadow=use_shadow, label=f"{kind.lower()}, blocker, use_shadow {use_shadow}")
            for kind in ("SUN", "SPOT") for use_shadow in (True, False)]


def add_blocker(scene, name: str = "Blocker", location=(0.0, 0.0, BLOCKER_Z), size: float = 0.5):
    """A cube of `size` (white, like the plane) centred at `location`."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=size)
    bm.to_mesh(mesh)
    bm.free()
    mesh.materials.append(scene.objects["UnitsPlane"].active_material)
    ob = bpy.data.objects.new(name, mesh)
    ob.location = location
    scene.collection.objects.link(ob)
    return ob


def add_shadow_light(scene, case: dict):
    ob = add_property_light(scene, dict(kind=case["kind"], props={}))
    ob.data.use_shadow = case["use_shadow"]
    return ob


# --- Light linking: a floor probe, a box probe, a blocker over the floor --------------------------------------

def linking_cases() -> list[dict]:
    """Each case: `side` ('receiver' or 'blocker'), `links` (what its collection holds: object or
    'child:<object>' -> 'INCLUDE' / 'EXCLUDE', None: no collection), and the light kinds it runs with."""
    receiver = [
        ("no collection", None),
        ("empty collection", {}),
        ("floor included", {"UnitsPlane": "INCLUDE"}),
        ("box excluded", {"LinkBox": "EXCLUDE"}),
        ("box included, floor excluded", {"LinkBox": "INCLUDE", "UnitsPlane": "EXCLUDE"}),
        ("box in an excluded child collection", {"child:LinkBox": "EXCLUDE"}),
        ("box in an included child collection, excluded itself", {"child:LinkBox": "INCLUDE", "LinkBox": "EXCLUDE"}),
    ]
    blocker = [
        ("no collection", None),
        ("empty collection", {}),
        ("floor included", {"UnitsPlane": "INCLUDE"}),
        ("blocker excluded", {"Blocker": "EXCLUDE"}),
        ("blocker included", {"Blocker": "INCLUDE"}),
    ]
    out = [dict(side="receiver", name=name, links=links, kinds=("SUN", "SPOT", "POINT")) for name, links in receiver]
    out += [dict(side="blocker", name=name, links=links, kinds=("SUN", "SPOT", "POINT")) for name, links in blocker]
    for case in out:
        case["labels"] = {kind: f"{kind.lower()}, {case['side']}s: {case['name']}" for kind in case["kinds"]}
    return out


def linking_scene(scene) -> None:
    """light_unit_cases' white plane with a white box (its top at z = BOX_SIZE) at PROBE['box'], and a
    blocker over PROBE['floor'] (hidden until a blocker case shows it)."""
    units.plane_scene(scene)
    box = add_blocker(scene, "LinkBox", (*PROBE["box"], BOX_SIZE / 2), BOX_SIZE)
    box.hide_render = False
    blocker = add_blocker(scene)
    blocker.hide_render = True


def look_at(scene, probe: str) -> None:
    """The tiny camera straight above the probe (1 m above the floor; the box's top is 0.5 m below it)."""
    scene.camera.location = (*PROBE[probe], 1.0)


def add_linking_light(scene, kind: str, side: str):
    """A light straight above the floor's probe (a spot wide enough to reach the box), shadows on for
    blocker cases."""
    ob = add_property_light(scene, dict(kind=kind, props={}))
    if kind == "SPOT":
        ob.data.spot_size = math.radians(LINK_SPOT_DEGREES)
        ob.data.spot_blend = 0.0
    ob.data.use_shadow = side == "blocker"
    scene.objects["Blocker"].hide_render = side != "blocker"
    return ob


def set_links(scene, light, side: str, links: dict | None) -> list:
    """Give `light` its receiver or blocker collection holding `links`; returns the collections made
    (for remove_links)."""
    if links is None:
        return []
    collection = bpy.data.collections.new(f"{light.name} {side}s")
    made = [collection]
    for target, state in links.items():
        if target.startswith("child:"):
            child = bpy.data.collections.new(f"{light.name} {side} child")
            child.objects.link(scene.objects[target[len("child:"):]])
            collection.children.link(child)
            made.append(child)  # collection_children runs beside children (4.2 names no collection in it)
            entry = collection.collection_children[list(collection.children).index(child)]
        else:
            collection.objects.link(scene.objects[target])
            entry = collection.collection_objects[[o.name for o in collection.objects].index(target)]
        entry.light_linking.link_state = state
    setattr(light.light_linking, f"{side}_collection", collection)
    return made


def remove_links(collections) -> None:
    for collection in reversed(collections):
        bpy.data.collections.remove(collection)


def final_states(links: dict) -> dict:
    """Object name -> its final link state: child collections first, then the collection's own objects,
    a later entry overriding an earlier one (Blender's order)."""
    states = {}
    for name, state in links.items():
        if name.startswith("child:"):
            states[name[len("child:"):]] = state
    states.update((name, state) for name, state in links.items() if not name.startswith("child:"))
    return states


def expected_lit(case: dict, probe: str) -> bool:
    """Whether the light reaches the probe, by Blender's rules (for the table; EEVEE is the judge): an
    object in the collection is linked when INCLUDE, not when EXCLUDE; one outside it is linked unless
    some object is included."""
    links = case["links"]
    if case["side"] == "blocker" and probe == "box":
        return True
    if links is None:
        return case["side"] == "receiver"
    states = final_states(links)
    target = {"floor": "UnitsPlane", "box": "LinkBox"}[probe] if case["side"] == "receiver" else "Blocker"
    linked = states[target] == "INCLUDE" if target in states else "INCLUDE" not in states.values()
    return linked if case["side"] == "receiver" else not linked
