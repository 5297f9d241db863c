"""Ray-traced truth for sun shadows on a floor, and what our shadow maps make of it.

Shared by benchmarks/accuracy/cascades.py (the cascade study), benchmarks and tests/test_cascades.py.
The scene: the Utah teapot (the repository has no Stanford bunny; the teapot is as non-convex,
with its handle, spout and lid) standing on a square white floor of any size, under one sun,
seen by a perspective camera framing the teapot as a user would. The truth is vectorised:
camera rays meet the floor plane analytically; only rays whose path crosses the teapot's
bounding box are ray cast against its BVH (mathutils.bvhtree), from the camera (is the floor
hidden?) and from the floor towards the sun (is it shadowed?).
"""

from __future__ import annotations

import math

import bmesh
import bpy
import numpy as np
from mathutils import Vector
from mathutils.bvhtree import BVHTree

SUN_DIRECTION = (-0.75, 0.35, 0.62)  # towards the sun: 53 degrees from the zenith, behind the teapot
CAMERA_LOCATION, CAMERA_TARGET = (3.0, -3.6, 2.0), (0.3, -0.2, 0.4)


def teapot_scene(scene, floor_size: float, sd, clip_end: float = 100.0, lens: float = 40.0):
    """Floor (white, floor_size across, its centre at the origin), teapot (height 1.2) on it, a sun casting,
    a perspective camera. Returns (teapot, sun, camera) objects."""
    mesh = bpy.data.meshes.new("TruthFloor")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=floor_size / 2)
    bm.to_mesh(mesh)
    bm.free()
    material = bpy.data.materials.new("TruthFloor")
    material.diffuse_color = (1.0, 1.0, 1.0, 1.0)
    mesh.materials.append(material)
    scene.collection.objects.link(bpy.data.objects.new("TruthFloor", mesh))
    pot = sd.demos.add_teapot(scene, "TruthTeapot", resolution=8, height=1.2, color=(0.9, 0.6, 0.4, 1.0))
    pot.rotation_euler = (0.0, 0.0, 0.4)
    sun = sd.demos.add_sun(scene, "TruthSun", (1.0, 1.0, 1.0), SUN_DIRECTION, 0.8, shadow=True)
    sun.data.angle = 0.0  # a point in the sky: the rays' hard shadow (Blender's default Angle softens it)
    data = bpy.data.cameras.new("TruthCamera")
    data.lens, data.clip_end = lens, clip_end
    camera = bpy.data.objects.new("TruthCamera", data)
    scene.collection.objects.link(camera)
    camera.location = CAMERA_LOCATION
    direction = Vector(CAMERA_TARGET) - Vector(CAMERA_LOCATION)
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()
    scene.camera = camera
    return pot, sun, camera


def camera_rays(depsgraph, camera, width: int, height: int):
    """World origin (H, W, 3) and unit direction of the ray through every pixel centre, row 0 at the top."""
    projection = np.array(camera.calc_matrix_camera(depsgraph, x=width, y=height))
    inverse = np.array(camera.matrix_world) @ np.linalg.inv(projection)
    x, y = np.meshgrid((np.arange(width) + 0.5) / width * 2 - 1, 1 - (np.arange(height) + 0.5) / height * 2)
    ones = np.ones_like(x)
    near = np.stack([x, y, -ones, ones], axis=-1) @ inverse.T
    far = np.stack([x, y, ones, ones], axis=-1) @ inverse.T
    near, far = near[..., :3] / near[..., 3:], far[..., :3] / far[..., 3:]
    direction = far - near
    return near, direction / np.linalg.norm(direction, axis=-1, keepdims=True)


def _hits_box(origins, directions, low, high, reach) -> np.ndarray:
    """Slab test: does each ray (N, 3) cross the box [low, high] within `reach` (N,) of its origin?"""
    with np.errstate(divide="ignore", invalid="ignore"):
        inverse = 1.0 / directions
        t0, t1 = (low - origins) * inverse, (high - origins) * inverse
    t_near = np.nanmax(np.minimum(t0, t1), axis=1)
    t_far = np.nanmin(np.maximum(t0, t1), axis=1)
    return (t_near <= t_far) & (t_far >= 0.0) & (t_near <= reach)


def _ray_casts(tree, origins, directions, reach) -> np.ndarray:
    hits = np.zeros(len(origins), bool)
    for i, (origin, direction, distance) in enumerate(zip(origins.tolist(), directions.tolist(), reach.tolist())):
        hits[i] = tree.ray_cast(Vector(origin), Vector(direction), distance)[0] is not None
    return hits


def floor_truth(scene, teapot, sun, floor_size: float, width: int, height: int, sd):
    """(floor, shadowed, positions): which pixels see the floor (not the teapot), which of those the
    teapot shadows from the sun (BVH ray casts), and the floor point each pixel sees (H, W, 3)."""
    depsgraph = sd.blender.render_api.evaluated_depsgraph(scene)
    pot = teapot.evaluated_get(depsgraph)
    camera = scene.camera.evaluated_get(depsgraph)
    matrix = np.array(pot.matrix_world)
    vertices = np.empty(len(pot.data.vertices) * 3)
    pot.data.vertices.foreach_get("co", vertices)
    vertices = vertices.reshape(-1, 3) @ matrix[:3, :3].T + matrix[:3, 3]
    tree = BVHTree.FromPolygons(vertices.tolist(), [p.vertices[:] for p in pot.data.polygons])
    low, high = vertices.min(axis=0) - 1e-6, vertices.max(axis=0) + 1e-6
    origins, directions = camera_rays(depsgraph, camera, width, height)
    origins, directions = origins.reshape(-1, 3), directions.reshape(-1, 3)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -origins[:, 2] / directions[:, 2]
    positions = origins + directions * np.where(t > 0, t, 0.0)[:, None]
    floor = (t > 0) & np.all(np.abs(positions[:, :2]) <= floor_size / 2, axis=1)
    candidates = np.nonzero(floor & _hits_box(origins, directions, low, high, t))[0]
    floor[candidates] &= ~_ray_casts(tree, origins[candidates], directions[candidates], t[candidates])
    to_sun = np.array(sun.evaluated_get(depsgraph).matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0)))
    to_sun /= np.linalg.norm(to_sun)
    starts = positions + np.array([0.0, 0.0, 1e-5])
    toward = np.broadcast_to(to_sun, starts.shape)
    shadowed = np.zeros(len(starts), bool)
    candidates = np.nonzero(floor & _hits_box(starts, toward, low, high, np.full(len(starts), np.inf)))[0]
    shadowed[candidates] = _ray_casts(tree, starts[candidates], toward[candidates], np.full(len(candidates), 1e9))
    return floor.reshape(height, width), shadowed.reshape(height, width), positions.reshape(height, width, 3)


def visibility(scene, sun, width: int, height: int, sd, camera=None) -> np.ndarray:
    """The share of the sun reaching each pixel's surface, from three renders (shadowed, unshadowed, sun
    off): 1 lit, 0 in full shadow, between at filtered edges; NaN where the sun adds nothing."""
    data = sun.data
    shadowed = sd.render_image(scene, width, height, camera=camera)[..., 0].astype(np.float64)
    data.use_shadow = False
    plain = sd.render_image(scene, width, height, camera=camera)[..., 0].astype(np.float64)
    energy, data.energy = data.energy, 0.0
    dark = sd.render_image(scene, width, height, camera=camera)[..., 0].astype(np.float64)
    data.energy, data.use_shadow = energy, True
    span = plain - dark
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(span > 1e-4, (shadowed - dark) / span, np.nan)


def iou(measured: np.ndarray, truth: np.ndarray) -> float:
    union = (measured | truth).sum()
    return float((measured & truth).sum() / union) if union else 1.0


def project(camera_matrix_world, projection, points: np.ndarray, width: int, height: int) -> np.ndarray:
    """Pixel coordinates (column, row from the top, float) of world points (..., 3) seen by a camera."""
    view_projection = np.array(projection) @ np.linalg.inv(np.array(camera_matrix_world))
    clip = np.concatenate([points, np.ones(points.shape[:-1] + (1,))], axis=-1) @ view_projection.T
    ndc = clip[..., :2] / clip[..., 3:]
    return np.stack([(ndc[..., 0] + 1) / 2 * width - 0.5, (1 - ndc[..., 1]) / 2 * height - 0.5], axis=-1)


def _grow(mask: np.ndarray, radius: int) -> np.ndarray:
    grown = mask.copy()
    for dy in range(-radius, radius + 1):
        for dx in range(-radius, radius + 1):
            grown |= np.roll(np.roll(mask, dy, 0), dx, 1)
    return grown


def edge_displacement(frame_a: dict, frame_b: dict, pixels_in_a: np.ndarray, search: int = 8) -> dict:
    """How far shadow edges moved between two frames of a moving camera, in pixels.

    Each frame is {"floor", "mask" (our shadow), "truth" (ray-cast shadow)}. Every floor pixel of
    frame B (2 pixels away from where either frame sees the teapot: its silhouette moves by
    parallax) is looked up at the nearest pixel of A where its floor point falls (pixels_in_a).
    A pixel whose shadow state differs there while the ray-cast truth's does not has changed
    because the shadow map did (a truth that changes too is the new pixel grid sampling a thin
    shadow differently). Such a pixel lies d pixels from the nearest edge of A's shadow: the edge
    moved by at least d. Returns the largest d (0: no such pixel) and the counts."""
    height, width = frame_a["mask"].shape
    column = np.rint(pixels_in_a[..., 0]).astype(int)
    row = np.rint(pixels_in_a[..., 1]).astype(int)
    near_teapot_a = _grow(~frame_a["floor"], 2)
    near_teapot_b = _grow(~frame_b["floor"], 2)
    inside = ~near_teapot_b & (column >= search) & (column < width - search) & (row >= search) & \
        (row < height - search)
    rows, columns = row[inside], column[inside]
    inside[inside] &= ~near_teapot_a[rows, columns]
    rows, columns = row[inside], column[inside]
    changed = frame_b["mask"][inside] != frame_a["mask"][rows, columns]
    truth_changed = frame_b["truth"][inside] != frame_a["truth"][rows, columns]
    unexplained = changed & ~truth_changed
    mask_a = frame_a["mask"]
    distance = np.full((height, width), float(search + 1))
    for d in range(search, 0, -1):  # Chebyshev distance to the nearest pixel of the other state
        ring = np.zeros_like(mask_a)
        for dy in range(-d, d + 1):
            for dx in range(-d, d + 1):
                if max(abs(dx), abs(dy)) == d:
                    ring |= np.roll(np.roll(mask_a, dy, 0), dx, 1) != mask_a
        distance[ring] = d
    moved = distance[rows[unexplained], columns[unexplained]]
    return {"compared_pixels": int(inside.sum()), "changed_pixels": int(changed.sum()),
            "changed_in_truth": int(truth_changed.sum()), "unexplained_pixels": int(unexplained.sum()),
            "max_displacement_px": float(moved.max()) if len(moved) else 0.0,
            "beyond_one_pixel": int((moved > 1).sum())}


def shadow_frame(scene, teapot, sun, floor_size, width, height, sd) -> dict:
    """One frame's floor, our shadow (visibility < 0.5), the truth, and the floor points (H, W, 3)."""
    visible = visibility(scene, sun, width, height, sd)
    floor, truth, positions = floor_truth(scene, teapot, sun, floor_size, width, height, sd)
    return {"floor": floor, "mask": floor & (np.nan_to_num(visible, nan=1.0) < 0.5), "truth": truth & floor,
            "positions": positions}


def camera_matrices(scene, width: int, height: int, sd):
    depsgraph = sd.blender.render_api.evaluated_depsgraph(scene)
    camera = scene.camera.evaluated_get(depsgraph)
    return camera.matrix_world.copy(), camera.calc_matrix_camera(depsgraph, x=width, y=height)


def shimmer(scene, teapot, sun, floor_size, width, height, sd, steps=(1,)) -> dict:
    """Move the camera sideways by quarter texels of the first cascade (`steps` of them) and measure how
    far our shadow edges move beyond what the truth does (edge_displacement), per step."""
    look_at(scene.camera, CAMERA_LOCATION)
    sd.render_image(scene, width, height)
    texel = sd.last_frame_stats()["shadow_maps"][0]["cascades"][0]["texel_world"]
    first = shadow_frame(scene, teapot, sun, floor_size, width, height, sd)
    matrix_world, projection = camera_matrices(scene, width, height, sd)
    right = camera_right(scene.camera)
    result = {"texel_world": texel, "steps": []}
    for step in steps:
        look_at(scene.camera, np.array(CAMERA_LOCATION) + right * texel * 0.25 * step)
        moved = shadow_frame(scene, teapot, sun, floor_size, width, height, sd)
        pixels = project(matrix_world, projection, moved["positions"], width, height)
        result["steps"].append({"quarter_texels": step, **edge_displacement(first, moved, pixels)})
    look_at(scene.camera, CAMERA_LOCATION)
    return result


def look_at(camera, location) -> None:
    camera.location = location
    direction = Vector(CAMERA_TARGET) - Vector(location)
    camera.rotation_euler = direction.to_track_quat("-Z", "Y").to_euler()


def camera_right(camera) -> np.ndarray:
    return np.array(camera.matrix_world.to_3x3().col[0])


def shadow_iou(scene, teapot, sun, floor_size, width, height, sd) -> dict:
    """IoU of the shadowed floor (visibility < 0.5) against the ray-cast truth, with the frame's stats."""
    floor, truth, _positions = floor_truth(scene, teapot, sun, floor_size, width, height, sd)
    visible = visibility(scene, sun, width, height, sd)
    measured = floor & (np.nan_to_num(visible, nan=1.0) < 0.5)
    truth = truth & floor
    return {"iou": iou(measured, truth), "false_shadow": int((measured & ~truth).sum()),
            "missed_shadow": int((truth & ~measured).sum()), "truth_pixels": int(truth.sum()),
            "floor_pixels": int(floor.sum())}


__all__ = ["teapot_scene", "floor_truth", "visibility", "iou", "edge_displacement", "shadow_iou", "project",
           "look_at", "camera_right", "math"]
