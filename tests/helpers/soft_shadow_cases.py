"""The soft-shadow cases: a floor, and over it a 4 m square (hidden from the camera) whose edge runs
along y at x = 0, at `height`; a spot straight over the edge at `light_height` of Radius `radius`, or a
sun straight above of Angle `angle`; an orthographic camera straight down over the edge. Shared by
benchmarks/eevee_soft_shadows.py (EEVEE's penumbrae, rendered once into tests/data/) and
tests/effects/test_soft_shadows.py (ours, against them).

A profile across the edge is the floor's light with the square casting over without (its visibility,
1 lit, 0 in shadow), averaged along the edge; the penumbra's width is where it goes from 10 % to 90 %."""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np

from .scenes import bmesh_object

SIZE = (128, 16)  # pixels across and along the edge
VIEW = 4.0  # metres across (the camera's ortho_scale)
DATA = "eevee_soft_shadows.json"
# (kind, size, occluder height, light height): a sun's angle in degrees, a spot's radius in metres
CASES = [("SUN", 5.0, 0.5, 0.0), ("SUN", 20.0, 0.5, 0.0), ("SUN", 20.0, 1.0, 0.0), ("SUN", 40.0, 0.5, 0.0),
         ("SPOT", 0.1, 1.0, 4.0), ("SPOT", 0.25, 1.0, 4.0), ("SPOT", 0.5, 1.0, 4.0), ("SPOT", 1.0, 1.0, 4.0),
         ("SPOT", 0.5, 2.0, 4.0)]


def case_name(case) -> str:
    kind, size, height, light_height = case
    return f"sun {size:g} deg, occluder at {height:g} m" if kind == "SUN" else \
        f"spot r {size:g} m at {light_height:g} m, occluder at {height:g} m"


def _plane(scene, name, half, location):
    return bmesh_object(scene, name, lambda bm: bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=half),
                        location)


def build(scene, case):
    """The case's objects in `scene` (empty, its World none: no ambient); returns the occluder."""
    kind, size, height, light_height = case
    _plane(scene, "Floor", 5.0, (0.0, 0.0, 0.0))
    occluder = _plane(scene, "Occluder", 2.0, (-2.0, 0.0, height))
    occluder.visible_camera = False
    light = bpy.data.lights.new("Light", kind)
    light.use_shadow = True
    if kind == "SUN":
        light.angle, light.energy = math.radians(size), 3.0
    else:
        light.shadow_soft_size, light.energy = size, 1000.0
        light.spot_size, light.spot_blend = math.radians(150.0), 0.0
    ob = bpy.data.objects.new("Light", light)
    ob.location = (0.0, 0.0, light_height or 5.0)
    scene.collection.objects.link(ob)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.data.type, camera.data.ortho_scale = "ORTHO", VIEW
    camera.location = (0.0, 0.0, 10.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    scene.render.resolution_x, scene.render.resolution_y = SIZE
    scene.render.resolution_percentage = 100
    return occluder


def profile(render, scene, occluder) -> np.ndarray:
    """The floor's visibility across the edge (SIZE[0] values, x from -VIEW / 2): render(scene) -> (H, W, 4)."""
    occluder.visible_shadow = False
    try:
        without = render(scene)[..., :3].mean(axis=-1)
    finally:
        occluder.visible_shadow = True
    with_shadow = render(scene)[..., :3].mean(axis=-1)  # last: the frame's stats are the shadow's
    rows = slice(SIZE[1] // 4, SIZE[1] - SIZE[1] // 4)
    return with_shadow[rows].mean(axis=0) / np.maximum(without[rows].mean(axis=0), 1e-12)


def pixel_x() -> np.ndarray:
    return ((np.arange(SIZE[0]) + 0.5) / SIZE[0] - 0.5) * VIEW


def penumbra_width(visibility) -> float:
    """Metres between 10 % and 90 % visibility, from the shadow side (linear between pixels)."""
    v = np.maximum.accumulate(np.clip(np.asarray(visibility, dtype=np.float64), 0.0, 1.0))  # monotonic
    x = pixel_x()
    low, high = (float(np.interp(level, v + np.arange(len(v)) * 1e-9, x)) for level in (0.1, 0.9))
    return high - low


def edge_mean(visibility, half: float = 0.1) -> float:
    """Mean visibility within `half` metres of the square's edge (x = 0)."""
    x = pixel_x()
    return float(np.asarray(visibility)[np.abs(x) < half].mean())


def geometric_width(case) -> float:
    """10-90 % width of a disc light's penumbra over a straight edge, from the geometry alone."""
    kind, size, height, light_height = case
    radius = height * math.tan(math.radians(size) / 2) if kind == "SUN" else size * height / (light_height - height)
    u = np.linspace(-1.0, 1.0, 20001)  # the edge's offset across the disc, in its radii
    seen = (np.arccos(-u) + u * np.sqrt(1 - u * u)) / math.pi  # the disc's share on the lit side
    return float(np.interp(0.9, seen, u) - np.interp(0.1, seen, u)) * radius
