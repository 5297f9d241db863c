"""Which spot and point lights can reach each object: a light whose range or cone misses the object's
bounds is left out of the object's light list (lighting_lib.glsl loops over that list only), so a light
that does not reach an object costs its fragments nothing.

A light's range: its Custom Distance when it has one (exact: both fall-offs are 0 from there on); else
for the inverse-square fall-off EEVEE's influence radius, the distance at which the light's brightest
channel (x the larger of its Diffuse and Specular factors, x a Blinn-Phong Specular strength above 1)
falls to the scene's Light Threshold (`scene.eevee.light_threshold`, default 0.01: the light a white
surface facing it would get, in the image's units): what lies beyond is dropped, as EEVEE drops it
(a Principled highlight's peak above its diffuse is not bounded by it, as in EEVEE); the Original
fall-off without a distance never ends. A spot's cone is exact: its blend ends at the cone's edge.
Objects that move across the shutter (motion blur) keep every light."""

from __future__ import annotations

from dataclasses import replace

import numpy as np

# Margins so that float32 shading at the exact edge is never cut: of a distance, of the cone's angle.
DISTANCE_MARGIN = 1e-4
CONE_MARGIN = 1e-3  # radians


def light_ranges(local_lights, threshold: float) -> np.ndarray:
    """Each light's reach in metres (inf: none)."""
    out = np.full(len(local_lights), np.inf)
    for i, light in enumerate(local_lights):
        if light.range >= 0.0:
            out[i] = light.range
        elif light.falloff == "INVERSE_SQUARE" and threshold > 0.0:
            power = float(np.max(np.abs(light.color[:3]))) * max(light.diffuse_factor, light.specular_factor) \
                * max(light.specular_strength, 1.0)
            out[i] = np.sqrt(power / threshold)
    return out


CORNERS = np.array([[x, y, z] for x in (0, 1) for y in (0, 1) for z in (0, 1)], dtype=np.float64)


def local_corners(objects) -> np.ndarray:
    """(N, 8, 3) object-space corners of each object's bounds, widened by its vertex reach."""
    bounds = np.array([o.entry.arrays.bounds for o in objects], dtype=np.float64).reshape(-1, 2, 3)
    reach = np.array([o.vertex_reach for o in objects], dtype=np.float64).reshape(-1, 3)
    low, high = bounds[:, 0] - reach, bounds[:, 1] + reach
    return low[:, None, :] + CORNERS[None] * (high - low)[:, None, :]


def world_corners(objects, local: np.ndarray | None = None) -> np.ndarray:
    """(N, 8, 3) world-space corners of each object's bounds (local_corners, or `local` given), at the
    frame's transform: what DrawObject.world_bounds gives, for all objects at once."""
    local = local_corners(objects) if local is None else local
    models = np.array([o.model for o in objects], dtype=np.float64).reshape(-1, 4, 4)
    return local @ models[:, :3, :3].transpose(0, 2, 1) + models[:, None, :3, 3]


def reach_mask(objects, local_lights, threshold: float) -> np.ndarray:
    """(N,) Python ints: bit i set where local light i may light the object (bits above the lights' set)."""
    count = len(objects)
    mask = np.full(count, -1, dtype=object)
    if not local_lights or not count:
        return mask
    corners = world_corners(objects)
    low, high = corners.min(axis=1), corners.max(axis=1)
    centre, radius = (low + high) / 2.0, np.linalg.norm(high - low, axis=1) / 2.0
    ranges = light_ranges(local_lights, threshold)
    for i, light in enumerate(local_lights):
        if light.kind == "AREA":
            continue  # in every object's loop: the area loop (area_light_lib.glsl) is not the object's list
        position = np.asarray(light.position[:3], dtype=np.float64)
        nearest = np.clip(position, low, high)  # the box's point nearest the light
        distance = np.linalg.norm(nearest - position, axis=1)
        reaches = distance <= ranges[i] * (1.0 + DISTANCE_MARGIN) + DISTANCE_MARGIN
        if light.kind == "SPOT":
            reaches &= _sphere_in_cone(light, centre, radius) & _box_in_cone(light, corners)
        mask[~reaches] &= ~(1 << i)  # (object ints: any number of lights)
    return mask


def _box_in_cone(light, corners: np.ndarray) -> np.ndarray:
    """False where every corner of a box is outside one face of an octagonal pyramid around the spot's
    cone (its faces touch the cone), or behind the light for a cone narrower than a half space."""
    half_angle = min(light.spot_size / 2.0, np.pi) + CONE_MARGIN
    if half_angle >= np.pi / 2.0:
        return np.ones(len(corners), dtype=bool)
    axis = np.asarray(light.axis[:3], dtype=np.float64)
    u = np.cross(axis, [1.0, 0.0, 0.0] if abs(axis[0]) < 0.9 else [0.0, 1.0, 0.0])
    u /= np.linalg.norm(u)
    v = np.cross(axis, u)
    angles = np.arange(8) * (np.pi / 4.0)
    sides = np.cos(angles)[:, None] * u + np.sin(angles)[:, None] * v  # (8, 3) unit, across the axis
    normals = np.cos(half_angle) * sides - np.sin(half_angle) * axis  # outward: the cone is at <= 0
    relative = corners - np.asarray(light.position[:3], dtype=np.float64)
    outside = (np.einsum("nkj,pj->npk", relative, normals) > 0.0).all(axis=2).any(axis=1)
    behind = (relative @ axis < 0.0).all(axis=1)
    return ~(outside | behind)


def _sphere_in_cone(light, centre: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Whether each bounding sphere touches the spot's cone (its full angle, blend included)."""
    half_angle = min(light.spot_size / 2.0, np.pi)
    to_centre = centre - np.asarray(light.position[:3], dtype=np.float64)
    distance = np.linalg.norm(to_centre, axis=1)
    inside = distance <= radius
    along = to_centre @ np.asarray(light.axis[:3], dtype=np.float64)
    off_axis = np.arctan2(np.linalg.norm(np.cross(to_centre, light.axis[:3]), axis=1), along)
    widening = np.arcsin(np.clip(radius / np.maximum(distance, 1e-30), 0.0, 1.0))
    return inside | (off_axis - widening <= half_angle + CONE_MARGIN)


def reach_masks(objects, local_lights, threshold: float) -> list:
    """`objects` with the spot and point lights that cannot reach each taken out of its light mask
    (light_masks[1]); those that move across the shutter as they are."""
    if not local_lights:
        return objects
    still = [o for o in objects if o.motion is None]
    masks = dict(zip((id(o) for o in still), reach_mask(still, local_lights, threshold)))
    return [ob if id(ob) not in masks or masks[id(ob)] == -1 else
            replace(ob, light_masks=(ob.light_masks[0], int(ob.light_masks[1] & masks[id(ob)]), *ob.light_masks[2:]))
            for ob in objects]


def light_list(mask: int, count: int) -> list[int]:
    """The indices of the frame's first `count` local lights in `mask`, ascending."""
    return [i for i in range(count) if (mask >> i) & 1]
