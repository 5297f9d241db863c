"""Spot and point lights (area lights: area.py): the float64 reference of lighting_lib.glsl's local_lights().

They are shaded in the LIT pass with the suns (one pass, one loop over a UBO array),
so this module holds the reference the tests and accuracy reports compare with.
"""

from __future__ import annotations

import numpy as np

from ...draw.frame_data import finite_color


def _normalize(v: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    length2 = np.sum(v * v, axis=-1, keepdims=True)
    ok = (length2 > 1e-24) & (length2 < 1e30)
    return np.where(ok, v / np.sqrt(np.where(ok, length2, 1.0)), fallback)


def range_falloff(d: np.ndarray, light_range: float) -> np.ndarray:
    """1 - smoothstep(0, range, d); 0 for range 0."""
    if light_range <= 0.0:
        return np.zeros_like(d)
    t = np.clip(d / light_range, 0.0, 1.0)
    return 1.0 - t * t * (3.0 - 2.0 * t)


def spot_cone(one_minus_cos: np.ndarray, one_minus_cos_half: float, blend_width: float) -> np.ndarray:
    if blend_width <= 0.0:
        return (one_minus_cos <= one_minus_cos_half).astype(np.float64)
    t = np.clip((one_minus_cos_half - one_minus_cos) / blend_width, 0.0, 1.0)
    return t * t * (3.0 - 2.0 * t)


def attenuation(d: np.ndarray, light) -> np.ndarray:
    if light.falloff == "ORIGINAL":
        return np.ones_like(d) if light.range < -0.5 else range_falloff(d, light.range)
    return 1.0 / np.maximum(d * d, light.radius**2) * range_window(d, light.range)


def range_window(d: np.ndarray, light_range: float) -> np.ndarray:
    """A Custom Distance's smooth end, (1 - (d / range)^4)^2 clamped: 1 without one (-1), 0 at range 0."""
    if light_range < -0.5:  # -1: no custom distance
        return np.ones_like(d)
    if light_range <= 0:
        return np.zeros_like(d)
    x = np.clip(d / light_range, 0.0, 1.0)
    window = np.clip(1.0 - x**4, 0.0, 1.0)
    return window * window


def local_light_at(positions, light) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(unit vectors towards the light, its radiance there (colour x cone x attenuation), distance) at
    each position: lighting_lib.glsl's local_light_at without the shadow."""
    positions = np.asarray(positions, dtype=np.float64)
    axis = np.asarray(light.axis, dtype=np.float64)
    to_light = np.asarray(light.position, dtype=np.float64) - positions
    d = np.linalg.norm(to_light, axis=-1)
    l = _normalize(to_light, -axis)
    chord = -l - axis
    if light.one_minus_cos_half > 2.0:
        cone = np.ones_like(d)
    else:
        cone = spot_cone(0.5 * np.sum(chord * chord, axis=-1), light.one_minus_cos_half, light.blend_width)
    return l, (cone * attenuation(d, light))[..., None] * finite_color(light.color), d


def local_light_reference(normals, positions, view_dirs, light) -> tuple[np.ndarray, np.ndarray]:
    """(diffuse, specular) rgb of one LocalLight at each point, in float64: the diffuse x its Diffuse
    factor, the highlight x its Specular factor."""
    normals = np.asarray(normals, dtype=np.float64)
    if light.kind == "AREA":  # no Blinn-Phong highlight (area_light_lib.glsl: area_lights_lambert)
        from .area import area_diffuse

        diffuse = area_diffuse(normals, positions, light)
        return diffuse, np.zeros_like(diffuse)
    l, radiance, _ = local_light_at(positions, light)
    n_dot_l = np.clip(np.sum(normals * l, axis=-1), 0.0, None)
    diffuse = n_dot_l[..., None] * radiance * light.diffuse_factor
    specular = np.zeros_like(diffuse)
    if light.specular_strength > 0:
        h = _normalize(l + np.asarray(view_dirs, dtype=np.float64), normals)
        n_dot_h = np.clip(np.sum(normals * h, axis=-1), 0.0, None)
        lit = (n_dot_l > 0)[..., None]
        strength = light.specular_strength * light.specular_factor
        specular = np.where(lit, strength * n_dot_h[..., None] ** max(light.specular_hardness, 1.0) * radiance, 0.0)
    return diffuse, specular
