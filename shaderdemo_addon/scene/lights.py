"""The frame's lights as plain data: suns, spot and point lights in the form the shaders and the
float64 references use, in the scene's light units."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import boundary, light_units
from ..core.glsl_source import glsl_enum


@dataclass(frozen=True, eq=False)
class SunLight:
    name: str
    direction_to_light: np.ndarray  # unit, world space
    color: np.ndarray  # rgb: colour x strength (/ pi in Blender light units)
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))  # where its widget is drawn
    casts_shadow: bool = False  # Blender's use_shadow
    shadow_resolution: int = 0  # per-light override, 0: the scene's
    uid: int = 0  # the light object's session_uid: what its cached shadow map is keyed by
    light_group: str = ""  # Object > Shading > Light Group (the Combined_<group> pass it lights)


# Radiant intensity per watt of a spot or point light, with the diffuse 1/pi folded in:
# Blender's (Cycles/EEVEE) convention, so 1000 W at 5 m gives about 1 on a white surface.
INTENSITY_PER_WATT = 1.0 / (4.0 * np.pi**2)
FALLOFF_CODES = glsl_enum("LIGHT_FALLOFF", {"ORIGINAL": 0, "INVERSE_SQUARE": 1})  # GLSL: LIGHT_FALLOFF_ORIGINAL, ...
POINT_LIGHT_CONE = 3.0  # a 1 - cos(half angle) above 2: the cone never closes
@dataclass(frozen=True, eq=False)
class LocalLight:
    """A SPOT or POINT light in the form the shader and the float64 reference use."""

    name: str
    kind: str  # 'SPOT' or 'POINT'
    position: np.ndarray
    axis: np.ndarray  # unit aim: the light's -Z
    color: np.ndarray  # rgb: colour x energy x INTENSITY_PER_WATT
    radius: float  # inverse-square never divides by less than radius^2
    one_minus_cos_half: float  # 1 - cos(spot_size / 2); POINT_LIGHT_CONE for points
    blend_width: float  # one_minus_cos_half x spot_blend; 0 = hard edge
    range: float  # cutoff_distance when use_custom_distance, else -1 (none)
    falloff: str  # 'ORIGINAL' (1 - smoothstep(0, range, d)) or 'INVERSE_SQUARE'
    specular_strength: float
    specular_hardness: float
    target: np.ndarray | None = None  # position of a Track To / Damped Track target, for the widget
    spot_size: float = 0.0  # full cone angle, radians
    casts_shadow: bool = False
    shadow_resolution: int = 0
    uid: int = 0
    light_group: str = ""

    @property
    def falloff_code(self) -> int:
        return FALLOFF_CODES[self.falloff]


def add_light(snapshot, ob, world: np.ndarray, depsgraph, light_settings) -> None:
    """Add light object `ob` (world matrix `world`) to the snapshot's suns or local lights, its values
    checked at the boundary (`light_settings`: the effects' (effect, Settings) on lights)."""
    light = boundary.light_values(ob, snapshot.report, light_settings)  # its values checked; None: not usable
    if light is None:
        return
    if light.type not in {"SUN", "SPOT", "POINT"}:
        snapshot.warnings.append(f"light '{ob.name}' is an {light.type.lower()} light, which Shader Demo ignores")
        return
    z_axis = world[:3, 2]  # a light shines along its -Z axis
    length = np.linalg.norm(z_axis)
    if not np.isfinite(world).all() or length < 1e-12:
        snapshot.warnings.append(f"light '{ob.name}' has a degenerate transform and was ignored")
        return
    color = np.array(light.color, dtype=np.float64) * light.energy
    units = snapshot.values.light_units
    group = getattr(ob.original, "lightgroup", "")
    if light.type == "SUN":
        snapshot.suns.append(SunLight(ob.name, z_axis / length, color * light_units.SUN_SCALE[units],
                                      world[:3, 3].copy(),
                                      casts_shadow=bool(light.use_shadow),
                                      shadow_resolution=int(light.shaderdemo.shadows.resolution),
                                      uid=ob.original.session_uid, light_group=group))
        return
    settings = light.shaderdemo
    spot = light.type == "SPOT"
    half_angle = light.spot_size / 2.0 if spot else np.pi
    one_minus_cos_half = 2.0 * np.sin(half_angle / 2.0) ** 2 if spot else POINT_LIGHT_CONE
    snapshot.local_lights.append(LocalLight(
        name=ob.name, kind=light.type, position=world[:3, 3].copy(), axis=-z_axis / length,
        color=color * INTENSITY_PER_WATT, radius=max(float(light.shadow_soft_size), 1e-3),
        one_minus_cos_half=one_minus_cos_half, blend_width=one_minus_cos_half * light.spot_blend if spot else 0.0,
        range=float(light.cutoff_distance) if light.use_custom_distance else -1.0,
        falloff=light_units.light_falloff(settings.local_lights, units),
        specular_strength=float(settings.local_lights.specular_strength) if settings.local_lights.use_specular else 0.0,
        specular_hardness=float(settings.local_lights.specular_hardness),
        target=_track_target(ob.original, depsgraph), spot_size=float(light.spot_size) if spot else 2 * np.pi,
        casts_shadow=bool(light.use_shadow), shadow_resolution=int(settings.shadows.resolution),
        uid=ob.original.session_uid, light_group=group,
    ))


def _track_target(original, depsgraph) -> np.ndarray | None:
    """World position of the object a Track To / Damped Track / Locked Track constraint aims at."""
    for constraint in original.constraints:
        if constraint.type in {"TRACK_TO", "DAMPED_TRACK", "LOCKED_TRACK"} and constraint.target is not None \
                and constraint.enabled:
            target = constraint.target.evaluated_get(depsgraph)
            return np.array(target.matrix_world.translation, dtype=np.float64)
    return None
