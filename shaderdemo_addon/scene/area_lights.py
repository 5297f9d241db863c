"""Area lights (square, rectangle, disk, ellipse) as LocalLight entries of kind 'AREA': their centre,
normal and two half-axes in world space (the object's scale included, as Blender sizes them).

Power to radiance as EEVEE and Cycles give it (benchmarks/eevee_area_lights.py): a Lambertian emitter
of radiance P / (pi A), A the shape's area (an ellipse's pi/4 of its rectangle), so with the diffuse
1/pi folded in its colour is colour x P x 2^Exposure / pi^2 and a point's diffuse light is that times
the light's projected solid angle over A (area_light_lib.glsl). Spread is not drawn, as EEVEE does
not draw it (measured: EEVEE 5.0 gives one value from 1 to 180 degrees): a warning names it."""

from __future__ import annotations

import math

import numpy as np

AREA_POWER_SCALE = 1.0 / math.pi**2  # colour per watt: radiance P / (pi A), with the diffuse 1/pi
MIN_SIZE = 1.0e-3  # m: a smaller side is drawn this long (its light is the same: P / A x A), no area divides by 0
MAX_SIZE = 1.0e6  # m: the half-axes stay far inside float32 around the shading point
# A side is at least this share of the other: float32 keeps the narrow side's width beside the long one's
# coordinates (a line light's light is the same at any width: P / A x A), but for points that close to it.
MIN_ASPECT = 1.0e-4
ELLIPSES = {"DISK", "ELLIPSE"}


def _sizes(light) -> list[float]:
    size, size_y = float(light.size), float(light.size_y)  # both read (so checked at the boundary) for any shape
    return [size, size if light.shape in {"SQUARE", "DISK"} else size_y]


def lights_nothing(light, world: np.ndarray) -> bool:
    """Whether the light has no area (a Size or Size Y of 0, or a scale of 0): EEVEE draws no light then
    (measured: 0 on the floor where 1 cm gives 11)."""
    return any(size * float(np.linalg.norm(world[:3, column])) <= 0.0 for column, size in enumerate(_sizes(light)))


def half_axes(light, world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The shape's half-axes along the light's X and Y in world space: Size (and Size Y for a rectangle
    or an ellipse) x the object's scale, each at least MIN_SIZE and MIN_ASPECT of the other long."""
    directions, lengths = [], []
    for column, size in enumerate(_sizes(light)):
        axis = world[:3, column]
        length = float(np.linalg.norm(axis))
        directions.append(axis / length if length > 1e-12 else np.eye(3)[column])
        lengths.append(min(max(size * length, MIN_SIZE), MAX_SIZE))
    narrowest = MIN_ASPECT * max(lengths)
    return tuple(direction * 0.5 * max(length, narrowest) for direction, length in zip(directions, lengths))


def area(half_x: np.ndarray, half_y: np.ndarray, ellipse: bool) -> float:
    """The shape's area from its half-axes (a sheared transform's parallelogram)."""
    return float(np.linalg.norm(np.cross(half_x, half_y))) * (math.pi if ellipse else 4.0)


def equivalent_radius(half_x: np.ndarray, half_y: np.ndarray, ellipse: bool) -> float:
    """The radius of the disk of the same area: the light's size to its soft shadow and its highlight."""
    return math.sqrt(area(half_x, half_y, ellipse) / math.pi)


def not_drawn(name: str, light) -> list[str]:
    """An area light's properties that are not drawn (off their defaults)."""
    out = []
    if float(light.spread) < math.pi - 1e-6:
        out.append(f"light '{name}': spread = {math.degrees(float(light.spread)):.4g} deg (Cycles' emission cone) is "
                   f"not drawn: the light emits over its whole hemisphere, as EEVEE draws it")
    return out


def area_fields(light, world: np.ndarray) -> dict:
    """The LocalLight fields of area light `light` at `world`."""
    half_x, half_y = half_axes(light, world)
    ellipse = light.shape in ELLIPSES
    radius = equivalent_radius(half_x, half_y, ellipse)
    return dict(half_x=half_x, half_y=half_y, ellipse=ellipse, radius=max(radius, 1e-3), soft_size=radius)


def counts(local_lights, limit: int) -> tuple[int, int]:
    """(spot and point lights, area lights) the frame draws of `local_lights` (the area lights last:
    snapshot order), `limit` in all."""
    spots = sum(1 for light in local_lights if light.kind != "AREA")
    drawn = min(spots, limit)
    return drawn, min(len(local_lights) - spots, limit - drawn)
