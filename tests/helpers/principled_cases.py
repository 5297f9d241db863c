"""The Principled cases: a Principled sphere under one light kind (sun, spot, point) or a uniform World
alone, swept over roughness x metallic; the mean colour over the sphere's inner disc and over the
quadrant facing the light.

Shared by benchmarks/eevee_principled.py (EEVEE's numbers, once, into tests/data/eevee_principled.json)
and tests/effects/test_principled.py (ours against them and against the float64 reference). The camera
is orthographic, straight down, so the view direction is one vector and the reference is exact per
pixel; edge pixels (anti-aliasing) are left out of the means.
"""

from __future__ import annotations

import warnings

import bpy
import numpy as np

from . import scenes

SIZE = 64  # pixels a side
SCALE = 2.4  # the ortho camera's width (m): the unit sphere fills most of it
INNER = 0.95  # the discs' radius the means take (of the sphere's 1)
LIGHT_AT = (2.0, -1.5, 4.0)  # the spot and point light; the sun shines from this direction
GOLD = (1.0, 0.766, 0.336, 1.0)  # the metallic cases' base colour
GREY = (0.8, 0.8, 0.8, 1.0)
WORLD = (0.3, 0.3, 0.3)  # the World-only cases' uniform colour
ROUGHNESS = (0.0, 0.2, 0.5, 1.0)
KINDS = ("SUN", "SPOT", "POINT", "WORLD")


def cases() -> list[dict]:
    out = []
    for kind in KINDS:
        for metallic in (0.0, 1.0):
            for roughness in ROUGHNESS:
                out.append(dict(kind=kind, metallic=metallic, roughness=roughness,
                                label=f"{kind.lower()}, metallic {metallic:g}, roughness {roughness:g}"))
    for kind in ("WORLD", "SUN"):  # glass: Transmission Weight 1 (what EEVEE without raytracing shows)
        for roughness in (0.2, 0.5):
            out.append(dict(kind=kind, metallic=0.0, roughness=roughness, transmission=1.0,
                            label=f"{kind.lower()}, glass, roughness {roughness:g}"))
    return out


def build(scene):
    """The sphere (a default Principled material), the camera, a black World; in the Blender units."""
    scenes.in_blender_units(scene)
    scene.render.resolution_x = scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    scenes.ortho_camera(scene, scale=SCALE)
    ob = scenes.sphere(scene, "PrincipledSphere", color=GREY)
    material = ob.active_material
    if material.node_tree is None:  # Blender 4.x: a new material has no nodes until asked
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            material.use_nodes = True
    if scene.world is None:
        scene.world = bpy.data.worlds.new("PrincipledWorld")
    set_world(scene, (0.0, 0.0, 0.0))
    return ob


def set_world(scene, rgb) -> None:
    world = scene.world
    if world.node_tree is None:  # 4.x: a new World has no nodes until asked for them (5.0 always has)
        world.use_nodes = True
    tree = world.node_tree
    background = next(n for n in tree.nodes if n.type == "BACKGROUND")
    background.inputs["Color"].default_value = (*rgb, 1.0)
    background.inputs["Strength"].default_value = 1.0


def principled_node(ob):
    return next(n for n in ob.active_material.node_tree.nodes if n.type == "BSDF_PRINCIPLED")


def set_case(scene, ob, case: dict, **inputs):
    """The sphere's material and the case's light (returned, None for the World alone); `inputs`: more
    Principled inputs by name."""
    node = principled_node(ob)
    node.inputs["Base Color"].default_value = GOLD if case["metallic"] > 0 else GREY
    node.inputs["Metallic"].default_value = case["metallic"]
    node.inputs["Roughness"].default_value = case["roughness"]
    node.inputs["Transmission Weight"].default_value = case.get("transmission", 0.0)
    for name, value in inputs.items():
        node.inputs[name].default_value = value
    set_world(scene, WORLD if case["kind"] == "WORLD" else (0.0, 0.0, 0.0))
    if case["kind"] == "WORLD":
        return None
    data = bpy.data.lights.new(f"Principled{case['kind'].title()}", case["kind"])
    data.use_shadow = False
    data.specular_factor = 1.0
    if case["kind"] == "SUN":
        data.energy = 3.0
    else:
        data.energy = 1000.0
        data.shadow_soft_size = 0.1
    if case["kind"] == "SPOT":
        data.spot_size = np.radians(45.0)
        data.spot_blend = 0.15
    light = scenes.link(scene, data.name, data)
    light.location = LIGHT_AT if case["kind"] != "SUN" else (0.0, 0.0, 5.0)
    direction = -scenes.unit(LIGHT_AT)  # the light's -Z towards the sphere's centre
    light.rotation_euler = _aim(direction)
    return light


def _aim(direction):
    from mathutils import Vector

    return Vector(direction).to_track_quat("-Z", "Y").to_euler()


def discs() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(pixel mask of the inner disc, mask of its quadrant facing the light, unit normals (SIZE, SIZE, 3))."""
    x, y = scenes.ortho_pixel_centres(SIZE, SIZE, SCALE)
    r2 = x * x + y * y
    inner = r2 < INNER * INNER
    z = np.sqrt(np.clip(1.0 - r2, 0.0, 1.0))
    facing = inner & (x * LIGHT_AT[0] > 0) & (y * LIGHT_AT[1] > 0)
    return inner, facing, np.stack([x, y, z], axis=-1)


def means(image: np.ndarray) -> tuple[list, list]:
    """(mean rgb over the disc, over the facing quadrant) of an (SIZE, SIZE, >=3) image, row 0 at the top."""
    inner, facing, _ = discs()
    rgb = np.asarray(image, np.float64)[..., :3]
    return rgb[inner].mean(axis=0).tolist(), rgb[facing].mean(axis=0).tolist()


def snapshot_of(scene, width: int = SIZE, height: int = SIZE):
    """The scene's snapshot as our renderer takes it (its lights, the World's colour, the materials)."""
    from shaderdemo_addon.blender.render_api import evaluated_depsgraph
    from shaderdemo_addon.effects import EFFECTS
    from shaderdemo_addon.render.renderer import get_renderer
    from shaderdemo_addon.scene.camera import camera_view_from_object
    from shaderdemo_addon.scene.snapshot import build_snapshot

    depsgraph = evaluated_depsgraph(scene)
    camera = camera_view_from_object(depsgraph, scene.camera.evaluated_get(depsgraph), width, height)
    return build_snapshot(depsgraph, camera, get_renderer().meshes, "RENDER", EFFECTS)


def reference(scene, bsdf=None) -> np.ndarray:
    """(SIZE, SIZE, 3) float64 colour of the sphere's pixels (zeros off it): the snapshot's lights and World
    on the unit sphere seen straight down, by principled_reference; `bsdf`: its material's unless given."""
    from shaderdemo_addon.effects.lit.principled_reference import principled_reference

    snapshot = snapshot_of(scene)
    look = next(o for o in snapshot.objects if o.name == "PrincipledSphere").material(0)
    _, _, normals = discs()
    view = np.broadcast_to([0.0, 0.0, 1.0], normals.shape)
    return principled_reference(normals, normals, view, look.base_color[:3], bsdf or look.bsdf, snapshot.suns,
                                snapshot.local_lights, snapshot.values.ambient)
