"""Demo scenes, one per effect of the original program, each built in a scene of its own."""

from __future__ import annotations


import math

import bmesh
import bpy
from mathutils import Vector

from ..scene import teapot
from ..scene.light_units import DEMO_KEY


def _new_scene(title: str, demo_id: str):
    scene = bpy.data.scenes.new(f"Shader Demo: {title}")
    scene[DEMO_KEY] = demo_id
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"  # the demo program's units: its look (light_units.py)
    scene.render.resolution_x, scene.render.resolution_y = 960, 540
    scene.render.resolution_percentage = 100
    scene.view_settings.view_transform = "Standard"  # the original showed shaded values directly
    world = bpy.data.worlds.new(f"Shader Demo: {title}")
    world.color = (0.02, 0.02, 0.03)
    scene.world = world
    return scene


def _link(scene, name: str, data):
    ob = bpy.data.objects.new(name, data)
    scene.collection.objects.link(ob)
    return ob


def _look_at(ob, target=(0.0, 0.0, 0.0)) -> None:
    direction = Vector(target) - ob.location
    ob.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def add_camera(scene, location, target=(0.0, 0.0, 0.0)):
    camera = _link(scene, "Camera", bpy.data.cameras.new("Camera"))
    camera.location = location
    _look_at(camera, target)
    scene.camera = camera
    return camera


def new_material(name: str, color) -> bpy.types.Material:
    """A material of `color` as a user makes one (so EEVEE shows it too): its Viewport Display colour
    and, where it has nodes (every new material on Blender 5.0), its Principled BSDF's Base Color."""
    material = bpy.data.materials.new(name)
    set_material_color(material, color)
    return material


def set_material_color(material, color) -> None:
    """The colour a material renders with: Principled Base Color (when it has one) and Viewport Display."""
    material.diffuse_color = color
    tree = material.node_tree
    principled = next((n for n in tree.nodes if n.type == "BSDF_PRINCIPLED"), None) if tree is not None else None
    if principled is not None:
        principled.inputs["Base Color"].default_value = (*color[:3], 1.0)


def add_mesh(scene, name, build, color=(0.8, 0.8, 0.8, 1.0), smooth=False):
    """A mesh object built by build(bmesh) with one material of `color`, linked to the scene."""
    mesh = bpy.data.meshes.new(name)
    bm = bmesh.new()
    build(bm)
    bm.to_mesh(mesh)
    bm.free()
    if smooth:
        mesh.shade_smooth()
    mesh.materials.append(new_material(name, color))
    return _link(scene, name, mesh)


def add_uv_sphere(scene, name="Sphere", radius=1.0, segments=64, rings=32, color=(0.8, 0.8, 0.8, 1.0)):
    return add_mesh(scene, name, lambda bm: bmesh.ops.create_uvsphere(
        bm, u_segments=segments, v_segments=rings, radius=radius, calc_uvs=True), color, smooth=True)


def add_sun(scene, name, color, direction_to_light, strength=1.0, shadow=False):
    light = bpy.data.lights.new(name, "SUN")
    light.color = color
    light.energy = strength
    light.use_shadow = shadow
    ob = _link(scene, name, light)
    # A sun shines along its -Z axis: aim +Z at the light's direction.
    ob.rotation_euler = Vector(direction_to_light).to_track_quat("Z", "Y").to_euler()
    return ob


def build_directional_lights(scene) -> None:
    """The original's first demo: a sphere lit by four coloured directional lights."""
    add_uv_sphere(scene)
    add_sun(scene, "Sun Red", (1.0, 0.1, 0.05), (-1.0, -0.3, 0.2), 0.9)
    add_sun(scene, "Sun Green", (0.1, 1.0, 0.15), (1.0, -0.3, 0.2), 0.9)
    add_sun(scene, "Sun Blue", (0.1, 0.25, 1.0), (0.0, -0.3, -1.0), 0.9)
    add_sun(scene, "Sun White", (1.0, 1.0, 1.0), (0.0, -0.2, 1.0), 0.5)
    add_camera(scene, (0.0, -6.5, 0.8))


def add_plane(scene, name="Plane", size=10.0, color=(0.8, 0.8, 0.8, 1.0), subdivisions=0):
    return add_mesh(scene, name, lambda bm: bmesh.ops.create_grid(
        bm, x_segments=subdivisions + 1, y_segments=subdivisions + 1, size=size / 2, calc_uvs=True), color)


def add_spot(scene, name, location, target, color=(1.0, 1.0, 1.0), power=1000.0, size_degrees=45.0,
             blend=0.15, distance=None, shadow=False):
    """A spot aimed by a Track To constraint at an Empty: the original's light target."""
    light = bpy.data.lights.new(name, "SPOT")
    light.use_shadow = shadow
    light.color = color
    light.energy = power
    light.spot_size = math.radians(size_degrees)
    light.spot_blend = blend
    if distance is not None:
        light.use_custom_distance = True
        light.cutoff_distance = distance
    ob = _link(scene, name, light)
    ob.location = location
    empty = _link(scene, f"{name} Target", None)
    empty.empty_display_type = "SPHERE"
    empty.empty_display_size = 0.2
    empty.location = target
    track = ob.constraints.new("TRACK_TO")
    track.target = empty
    track.track_axis = "TRACK_NEGATIVE_Z"
    track.up_axis = "UP_Y"
    return ob


def build_spot_light(scene) -> None:
    """The original's spot-light demo: a plane and a sphere under one spot aimed at a target."""
    add_plane(scene, size=12.0)
    ball = add_uv_sphere(scene, color=(0.9, 0.85, 0.8, 1.0))
    ball.location = (0.0, 0.0, 1.0)
    spot = add_spot(scene, "Spot", (3.0, -3.0, 6.0), (0.0, 0.0, 0.0), color=(1.0, 0.95, 0.8),
                    power=50.0, size_degrees=50.0, blend=0.25, distance=14.0, shadow=True)
    spot.data.shaderdemo.local_lights.use_specular = True
    scene.shaderdemo.ambient_color = (0.08, 0.08, 0.1)
    scene.shaderdemo.widgets.in_render = True
    add_camera(scene, (9.0, -11.5, 7.5), (0.0, 0.0, 0.5))


def build_wave(scene) -> None:
    """The original's wave demo: a finely subdivided plane waving under lights."""
    water = add_plane(scene, "Water", size=8.0, color=(0.25, 0.55, 0.9, 1.0), subdivisions=127)
    water.data.shade_smooth()
    settings = water.shaderdemo
    settings.wave.enabled = True
    settings.wave.height = 0.25
    settings.wave.length = 2.5
    settings.wave.speed = 0.5
    settings.wave.direction = "CROSSED"
    add_sun(scene, "Sun Key", (1.0, 0.95, 0.85), (0.5, -0.8, 0.6), 0.9)
    add_sun(scene, "Sun Fill", (0.4, 0.5, 1.0), (-0.8, 0.3, 0.4), 0.3)
    spot = add_spot(scene, "Spot", (2.0, -2.0, 4.0), (0.5, 0.5, 0.0), power=40.0, size_degrees=35.0, blend=0.4,
                    distance=10.0)
    spot.data.shaderdemo.local_lights.use_specular = True
    spot.data.shaderdemo.local_lights.specular_hardness = 64.0
    scene.frame_start, scene.frame_end = 1, 96
    scene.frame_set(12)
    add_camera(scene, (0.0, -13.0, 8.5), (0.0, 0.0, -0.8))


def build_blur(scene) -> None:
    """The original's blur demo: the lit sphere scene, blurred (half resolution, 9 taps)."""
    build_directional_lights(scene)
    props = scene.shaderdemo
    props.blur.enabled = True
    props.blur.downscale, props.blur.taps, props.blur.sigma = "2", "9", 4.0


def add_cube(scene, name="Cube", size=1.5, color=(0.8, 0.8, 0.8, 1.0)):
    return add_mesh(scene, name, lambda bm: bmesh.ops.create_cube(bm, size=size, calc_uvs=True), color)


def build_cel(scene) -> None:
    """The original's cel demo: a high-poly sphere and a cube, toon-shaded with a coloured outline
    (the cube's hard edges are what the original's outline could not handle)."""
    ball = add_uv_sphere(scene, "Sphere", segments=96, rings=48, color=(0.95, 0.45, 0.2, 1.0))
    ball.location = (-1.4, 0.0, 0.0)
    box = add_cube(scene, "Cube", size=1.5, color=(0.3, 0.6, 0.95, 1.0))
    box.location = (1.5, 0.0, 0.0)
    box.rotation_euler = (0.45, 0.3, 0.6)
    for ob, outline in ((ball, (0.15, 0.05, 0.0)), (box, (0.0, 0.05, 0.2))):
        settings = ob.shaderdemo
        settings.shading_model = "CEL"
        settings.outline.enabled = True
        settings.outline.color = outline
        settings.outline.width = 3.0
        settings.outline.width_mode = "PIXELS"
    add_sun(scene, "Sun", (1.0, 1.0, 1.0), (-0.4, -0.6, 0.7), 1.0)
    scene.world.color = (0.85, 0.85, 0.8)
    add_camera(scene, (0.0, -9.5, 1.8), (0.0, 0.0, 0.0))


def add_icosphere(scene, name="Icosphere", subdivisions=1, color=(0.8, 0.8, 0.8, 1.0)):
    return add_mesh(scene, name, lambda bm: bmesh.ops.create_icosphere(
        bm, subdivisions=subdivisions, radius=1.0, calc_uvs=True), color, smooth=True)


def build_tessellation(scene) -> None:
    """The original's tessellation demo: a coarse sphere and a single triangle, tessellated (factor 4,
    the original's), in wireframe over shading; the sphere as PN triangles, so it becomes round."""
    ball = add_icosphere(scene, "Coarse Sphere", subdivisions=1, color=(0.85, 0.7, 0.5, 1.0))
    ball.location = (-1.4, 0.0, 0.0)
    mesh = bpy.data.meshes.new("Triangle")
    mesh.from_pydata([(-1.0, 0.0, -0.9), (1.0, 0.0, -0.9), (0.0, 0.0, 1.0)], [], [(0, 1, 2)])
    mesh.materials.append(new_material("Triangle", (0.5, 0.7, 0.9, 1.0)))
    triangle = _link(scene, "Triangle", mesh)
    triangle.location = (1.4, 0.0, 0.0)
    for ob, surface in ((ball, "PN"), (triangle, "FLAT")):
        settings = ob.shaderdemo
        settings.tessellation.enabled = True
        settings.tessellation.edge_factor = settings.tessellation.inside_factor = 4.0
        settings.tessellation.surface = surface
    scene.shaderdemo.wireframe.enabled = True
    scene.shaderdemo.wireframe.color = (0.05, 0.05, 0.05)
    add_sun(scene, "Sun", (1.0, 1.0, 1.0), (-0.3, -1.0, 0.6), 0.8)
    add_camera(scene, (0.0, -7.0, 0.3), (0.0, 0.0, 0.0))


def add_teapot(scene, name="Teapot", resolution=8, height=2.0, color=(0.8, 0.8, 0.8, 1.0)):
    """The Utah teapot (teapot.py), standing on its bottom at the object's origin."""
    mesh = teapot.teapot_mesh(name, resolution, height)
    mesh.materials.append(new_material(name, color))
    return _link(scene, name, mesh)


def build_shadows(scene) -> None:
    """The original's shadow demo: a floor, the teapot on it and a second object above it, under a
    sun and a spot, both casting."""
    add_plane(scene, "Floor", size=14.0, color=(0.85, 0.85, 0.8, 1.0))
    pot = add_teapot(scene, "Teapot", resolution=10, height=1.8, color=(0.9, 0.5, 0.3, 1.0))
    pot.location = (-1.2, 0.3, 0.0)
    pot.rotation_euler = (0.0, 0.0, 0.55)  # profile to the camera: spout right, handle left
    drone = add_cube(scene, "Drone", size=1.0, color=(0.3, 0.55, 0.9, 1.0))
    drone.location = (1.6, -0.4, 2.2)
    drone.scale = (1.4, 0.9, 0.25)
    drone.rotation_euler = (0.0, 0.2, 0.6)
    add_sun(scene, "Sun", (1.0, 0.97, 0.9), (0.5, -0.35, 0.8), 0.55, shadow=True)
    add_spot(scene, "Spot", (-3.5, -4.0, 6.0), (0.5, 0.5, 0.0), color=(0.7, 0.8, 1.0), power=60.0, size_degrees=40.0,
             blend=0.3, distance=16.0, shadow=True)
    scene.shaderdemo.ambient_color = (0.15, 0.15, 0.17)
    scene.shaderdemo.shadows.cascade_count = 1  # the original's one map: a 14-unit floor needs no cascades
    add_camera(scene, (8.0, -12.5, 8.5), (0.0, 0.0, 0.8))


# id -> (menu label, description, builder). Later effects add their demos here.
DEMOS = {
    "DIRECTIONAL_LIGHTS": ("Directional Lights", "A sphere lit by four coloured sun lights", build_directional_lights),
    "SPOT_LIGHT": ("Spot Light", "A plane and a sphere under a spot aimed at a target, with its widget",
                   build_spot_light),
    "WAVE": ("Wave", "A finely subdivided plane waving under lights", build_wave),
    "BLUR": ("Blur", "The lit sphere, blurred by the downscale / horizontal / vertical / upscale chain", build_blur),
    "CEL": ("Cel", "A sphere and a cube, toon-shaded with a coloured outline", build_cel),
    "TESSELLATION": ("Tessellation", "A coarse sphere and a triangle, subdivided, in wireframe over shading",
                     build_tessellation),
    "SHADOWS": ("Shadows", "A floor, the teapot and an object above it, shadowed by a sun and a spot", build_shadows),
}


def demo_scene(demo_id: str):
    """The demo's scene, built the first time it is asked for."""
    for scene in bpy.data.scenes:
        if scene.get(DEMO_KEY) == demo_id:
            return scene
    title, _description, builder = DEMOS[demo_id]
    scene = _new_scene(title, demo_id)
    builder(scene)
    return scene


def slug(demo_id: str) -> str:
    """File-name form of a demo id: DIRECTIONAL_LIGHTS -> directional_lights."""
    return demo_id.lower()


def demo_id_from_slug(name: str) -> str:
    demo_id = name.strip().upper().replace("-", "_")
    if demo_id not in DEMOS:
        raise KeyError(f"unknown demo '{name}'; choose from: {', '.join(slug(d) for d in DEMOS)}")
    return demo_id


__all__ = ["DEMOS", "demo_scene", "slug", "demo_id_from_slug"]
