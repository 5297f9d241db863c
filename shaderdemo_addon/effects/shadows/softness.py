"""Soft shadows from a light's size, as Blender defines it: a sun's Angle (the disc it covers in the
sky), a spot's or point's Radius (shadow_soft_size: a sphere). The lookup (shadow_lib.glsl,
shadow_soft_compare) is PCSS: a blocker search, then a filter over the penumbra the blockers' mean
distance gives; it is compiled in only for a light whose penumbra can reach past the hard filter.

Why filtering and not the light spread over the render samples (exact in the limit): a jittered light
needs its map drawn again for every sample and every pixel shaded again (nothing of a sample could be
kept), while the filter's map is drawn once and still scenes re-use it across frames
(docs/benchmarks.md, "Soft shadows", measures both)."""

from __future__ import annotations

import math

import numpy as np

MAX_SUN_HALF_ANGLE = math.radians(89.0)  # a sun's angle up to 180 degrees: tan(angle / 2) stays finite
MAX_SHARE = 0.0625  # shadow_lib.glsl: SHADOW_SOFT_MAX_SHARE (the discs' cap, a share of the tile's side)


def light_size(light) -> float:
    """A sun's tan(angle / 2) or a local light's radius; 0: a hard light."""
    if hasattr(light, "direction_to_light"):
        return math.tan(min(max(float(light.angle), 0.0) / 2.0, MAX_SUN_HALF_ANGLE))
    return max(float(light.soft_size), 0.0)


def penumbra_texels(size: float, receiver: float, blocker: float, texel: float, perspective: bool,
                    side: int) -> float:
    """float64 mirror of shadow_lib.glsl's shadow_penumbra_texels: the penumbra's radius in texels of a
    blocker at distance `blocker` over a receiver at `receiver` (texel: its world size at distance 1 in
    perspective, at any distance in orthographic), capped at MAX_SHARE of the tile's `side`."""
    at_receiver = texel * (receiver if perspective else 1.0)
    spread = size / max(at_receiver, 1e-30) * max(receiver - blocker, 0.0) / (max(blocker, 1e-30) if perspective else 1.0)
    return min(spread, side * MAX_SHARE)


def reaches_past(size: float, fits, perspective: bool, hard_radius: int, side: int) -> bool:
    """Whether a blocker at the map's near plane can cast a penumbra wider than the hard filter on a
    receiver at its far plane, on any of its tiles (cascades.CascadeFit): else the hard lookup is exact."""
    if not size > 0.0:
        return False
    widest = max(penumbra_texels(size, c.far, c.near, c.texel_world, perspective, side) for c in fits)
    return bool(np.isfinite(widest)) and widest > hard_radius + 0.5
