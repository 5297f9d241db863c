"""Area lights: the float64 reference of area_light_lib.glsl (the shape's projected solid angle clipped
to the horizon, its point-light limit, the representative point of its highlight), vectorised over
points."""

from __future__ import annotations

import numpy as np

from ...draw.frame_data import finite_color
from ...scene import area_lights
from . import _normalize, range_window

SMALL = 0.02  # area_light_lib.glsl: AREA_SMALL
ELLIPSE_SIDES = 16
ELLIPSE_FAR = 0.25  # AREA_ELLIPSE_FAR: an ellipse seen smaller than this (radius / distance) is an 8-gon


def equal_area_scale(sides: int) -> float:
    """The radius of the regular n-gon of the unit circle's area."""
    return float(np.sqrt(np.pi / (sides / 2 * np.sin(2 * np.pi / sides))))


def polygon(light, sides: int = ELLIPSE_SIDES) -> np.ndarray:
    """(sides, 3) world vertices of the light's shape in order around it (counter-clockwise about its +Z,
    clockwise for a mirrored light): a rectangle's corners, or the `sides`-gon of an ellipse's area."""
    if light.ellipse:
        t, r = np.arange(sides) * (2 * np.pi / sides), equal_area_scale(sides)
    else:  # the corners (1, 1), (-1, 1), (-1, -1), (1, -1) along the half-axes
        t, r = (np.arange(4) + 0.5) * (np.pi / 2), np.sqrt(2.0)
    return (np.asarray(light.position, np.float64) + r * (np.cos(t)[:, None] * light.half_x
                                                         + np.sin(t)[:, None] * light.half_y))


def _edge(a, b, n):
    c = np.cross(a, b)
    s = np.linalg.norm(c, axis=-1)
    theta = np.arctan2(s, np.sum(a * b, axis=-1))
    return np.where(s > 1e-12, theta / np.where(s > 1e-12, s, 1.0) * np.sum(c * n, axis=-1), 0.0)


def projected_solid_angle(vertices, points, normals) -> np.ndarray:
    """The projected solid angle of the convex polygon `vertices` above each point's horizon (exact
    clipping: each edge's part above it, and the arc along the horizon closing the clipped polygon)."""
    points, normals = np.broadcast_arrays(np.asarray(points, np.float64), np.asarray(normals, np.float64))
    rel = vertices[None, :, :] - points.reshape(-1, 1, 3)  # (P, V, 3)
    n = normals.reshape(-1, 1, 3)
    h = np.sum(rel * n, axis=-1)
    a, b = rel, np.roll(rel, -1, axis=1)
    ha, hb = h, np.roll(h, -1, axis=1)
    unit = lambda v: _normalize(v, np.broadcast_to(n, v.shape))  # noqa: E731
    with np.errstate(divide="ignore", invalid="ignore"):
        x = unit(a + (b - a) * np.where(ha != hb, ha / (ha - hb), 0.0)[..., None])
    above_a, above_b = ha >= 0, hb >= 0
    total = np.where(above_a & above_b, _edge(unit(a), unit(b), n), 0.0)
    total += np.where(above_a & ~above_b, _edge(unit(a), x, n), 0.0)
    total += np.where(~above_a & above_b, _edge(x, unit(b), n), 0.0)
    exits = above_a & ~above_b
    entries = ~above_a & above_b
    clipped = exits.any(axis=1)
    exit_point = np.take_along_axis(x, exits.argmax(axis=1)[:, None, None], axis=1)[:, 0]
    entry_point = np.take_along_axis(x, entries.argmax(axis=1)[:, None, None], axis=1)[:, 0]
    closing = np.where(clipped, _edge(exit_point, entry_point, n[:, 0]), 0.0)
    return np.abs(0.5 * (total.sum(axis=1) + closing)).reshape(points.shape[:-1])  # either winding


def area_diffuse(normals, positions, light) -> np.ndarray:
    """rgb diffuse light of area light `light` (a LocalLight of kind 'AREA') at each point, x its Diffuse
    factor, without its shadow: area_light_lib.glsl's area_light_at().diffuse."""
    positions = np.asarray(positions, np.float64)
    normals = np.broadcast_to(np.asarray(normals, np.float64), positions.shape)
    to_light = np.asarray(light.position, np.float64) - positions
    d = np.linalg.norm(to_light, axis=-1)
    height = -np.sum(to_light * light.axis, axis=-1)
    size = area_lights.area(light.half_x, light.half_y, light.ellipse)
    l = _normalize(to_light, -np.asarray(light.axis, np.float64))
    with np.errstate(divide="ignore", invalid="ignore"):
        point = size * np.maximum(height / d, 0.0) * np.maximum(np.sum(normals * l, axis=-1), 0.0) / (d * d)
    small = light.radius < SMALL * d
    psa = projected_solid_angle(polygon(light), positions, normals)
    if light.ellipse:
        far = light.radius < ELLIPSE_FAR * d
        psa = np.where(far, projected_solid_angle(polygon(light, ELLIPSE_SIDES // 2), positions, normals), psa)
    psa = np.where(small, np.nan_to_num(point), psa)
    visible = (height > 0) * range_window(d, light.range)
    return (visible * psa / size)[..., None] * finite_color(light.color) * light.diffuse_factor


def area_highlight_light(positions, normals, view_dirs, light) -> tuple:
    """(unit vectors to the representative point and to the centre, the light as a point light's (rgb, for
    unit N.L), the sine of the light's angular radius) at each point: what area_light_at() gives the
    highlight."""
    positions = np.asarray(positions, np.float64)
    n = np.broadcast_to(np.asarray(normals, np.float64), positions.shape)
    v = np.broadcast_to(np.asarray(view_dirs, np.float64), positions.shape)
    r = 2.0 * np.sum(n * v, axis=-1, keepdims=True) * n - v
    centre, axis = np.asarray(light.position, np.float64), np.asarray(light.axis, np.float64)
    to_light = centre - positions
    d = np.linalg.norm(to_light, axis=-1)
    height = -np.sum(to_light * axis, axis=-1)
    towards = np.sum(r * axis, axis=-1)
    far = 1e4 * np.maximum(d, light.radius)
    with np.errstate(divide="ignore", invalid="ignore"):
        reach = np.where(towards < -1e-4, height / -np.where(towards < -1e-4, towards, -1.0), far)
    local = positions + r * reach[..., None] - centre
    uv = np.stack([local @ light.half_x / (light.half_x @ light.half_x), local @ light.half_y / (light.half_y @ light.half_y)], -1)
    if light.ellipse:
        uv = uv / np.maximum(np.linalg.norm(uv, axis=-1, keepdims=True), 1.0)
    else:
        uv = np.clip(uv, -1.0, 1.0)
    to_point = centre + uv[..., :1] * light.half_x + uv[..., 1:] * light.half_y - positions
    centre_l = _normalize(to_light, -axis)
    l = _normalize(to_point, centre_l)
    size = area_lights.area(light.half_x, light.half_y, light.ellipse)
    facing = np.maximum(height / np.maximum(d, 1e-30), 0.0)
    visible = (height > 0) * range_window(d, light.range)
    radiance = (visible * facing / (d * d + size / np.pi))[..., None] * finite_color(light.color)
    return l, centre_l, radiance, light.radius / np.sqrt(d * d + light.radius**2)
