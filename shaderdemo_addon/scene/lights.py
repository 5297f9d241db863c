"""The frame's lights as plain data: suns, spot and point lights in the form the shaders and the
float64 references use, in the scene's light units.

What a light says and how it is drawn (docs/manual.md, "What a light says"): its colour x power
(strength) x the blackbody colour of its Temperature when Use Temperature is on (Blender's own,
Light.temperature_color: 4.5+) x 2^Exposure (4.5+); its Diffuse and Specular factors scale the
diffuse light and the highlight apart; Cast Shadow, Custom Distance and its light linking
(light_linking.py) are honoured. What it says that is not drawn is a warning of the frame
(`not_drawn`), never a silently different image; volume and transmission factors are not
warned about: nothing here draws volumes or transmission, so no image differs by them."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import area_lights, boundary, light_units
from .light_linking import LinkSet, link_set
from ..core.glsl_source import glsl_enum


@dataclass(frozen=True, eq=False)
class SunLight:
    name: str
    direction_to_light: np.ndarray  # unit, world space
    color: np.ndarray  # rgb: colour x blackbody x strength x 2^exposure (/ pi in Blender light units)
    position: np.ndarray = field(default_factory=lambda: np.zeros(3))  # where its widget is drawn
    casts_shadow: bool = False  # Blender's use_shadow
    shadow_resolution: int = 0  # per-light override, 0: the scene's
    uid: int = 0  # the light object's session_uid: what its cached shadow map is keyed by
    light_group: str = ""  # Object > Shading > Light Group (the Combined_<group> pass it lights)
    diffuse_factor: float = 1.0  # Blender's Diffuse factor (packed into its colour)
    specular_factor: float = 1.0  # Blender's Specular factor (a Principled material's highlight)
    receivers: LinkSet | None = None  # Light Linking > Receivers (None: every object)
    blockers: LinkSet | None = None  # Light Linking > Blockers (None: every caster)
    angle: float = 0.0  # Blender's Angle: the sun's disc in the sky, radians (its shadow's softness, a highlight's size)


# Radiant intensity per watt of a spot or point light, with the diffuse 1/pi folded in:
# Blender's (Cycles/EEVEE) convention, so 1000 W at 5 m gives about 1 on a white surface.
INTENSITY_PER_WATT = 1.0 / (4.0 * np.pi**2)
FALLOFF_CODES = glsl_enum("LIGHT_FALLOFF", {"ORIGINAL": 0, "INVERSE_SQUARE": 1})  # GLSL: LIGHT_FALLOFF_ORIGINAL, ...
POINT_LIGHT_CONE = 3.0  # a 1 - cos(half angle) above 2: the cone never closes
@dataclass(frozen=True, eq=False)
class LocalLight:
    """A SPOT, POINT or AREA light in the form the shader and the float64 reference use."""

    name: str
    kind: str  # 'SPOT', 'POINT' or 'AREA' (the frame's area lights come after the others)
    position: np.ndarray
    axis: np.ndarray  # unit aim: the light's -Z
    color: np.ndarray  # rgb: colour x blackbody x energy x 2^exposure x INTENSITY_PER_WATT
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
    diffuse_factor: float = 1.0  # Blender's Diffuse factor: the diffuse light's
    specular_factor: float = 1.0  # Blender's Specular factor: the highlight's (with specular_strength)
    receivers: LinkSet | None = None
    blockers: LinkSet | None = None
    soft_size: float = 0.0  # Blender's Radius (shadow_soft_size): its shadow's softness (0: hard)
    half_x: np.ndarray | None = None  # an AREA light's half-axes in world space (scene/area_lights.py)
    half_y: np.ndarray | None = None
    ellipse: bool = False  # an AREA light's Disk or Ellipse shape (else Square or Rectangle)

    @property
    def falloff_code(self) -> int:
        return FALLOFF_CODES[self.falloff]


# Read only while Use Temperature is on: the blackbody colour is part of the light's colour, so a
# temperature that is not a number leaves the light out, as a colour that is not one does.
TEMPERATURE_RULES = {
    "temperature": boundary.number(None, None, boundary.CLAMP, boundary.SKIP),  # Blender's 800 .. 20000 K
    "temperature_color": boundary.LIGHT_VALUE,  # Blender's blackbody of it (Light.temperature_color)
}


def add_light(snapshot, ob, world: np.ndarray, depsgraph, light_settings) -> None:
    """Add light object `ob` (world matrix `world`) to the snapshot's suns or local lights, its values
    checked at the boundary (`light_settings`: the effects' (effect, Settings) on lights)."""
    light = boundary.light_values(ob, snapshot.report, light_settings)  # its values checked; None: not usable
    if light is None:
        return
    if light.type not in {"SUN", "SPOT", "POINT", "AREA"}:
        snapshot.warnings.append(f"light '{ob.name}' is an {light.type.lower()} light, which Shader Demo ignores")
        return
    z_axis = world[:3, 2]  # a light shines along its -Z axis
    length = np.linalg.norm(z_axis)
    if not np.isfinite(world).all() or length < 1e-12:
        snapshot.warnings.append(f"light '{ob.name}' has a degenerate transform and was ignored")
        return
    color = np.array(light.color, dtype=np.float64) * light.energy * 2.0 ** float(getattr(light, "exposure", 0.0))
    if getattr(light, "use_temperature", False):  # 4.5+: Blender's blackbody colour, through the boundary
        try:
            tint = boundary.Checked(ob.data, TEMPERATURE_RULES, f"light '{ob.name}'", snapshot.report, "light")
        except boundary.Skip:  # a temperature that is not a number: the light is not used, with a warning
            return
        color = color * np.array(tint.temperature_color, dtype=np.float64)
    units = snapshot.values.light_units
    group = getattr(ob.original, "lightgroup", "")
    links = dict(receivers=link_set(ob, "receiver"), blockers=link_set(ob, "blocker"))
    for warning in not_drawn(ob.name, light, ob.data):
        if warning not in snapshot.warnings:  # once for the instances of one light
            snapshot.warnings.append(warning)
    if light.type == "SUN":
        snapshot.suns.append(SunLight(ob.name, z_axis / length, color * light_units.SUN_SCALE[units],
                                      world[:3, 3].copy(),
                                      casts_shadow=bool(light.use_shadow),
                                      shadow_resolution=int(light.shaderdemo.shadows.resolution),
                                      uid=ob.original.session_uid, light_group=group,
                                      diffuse_factor=float(light.diffuse_factor),
                                      specular_factor=float(light.specular_factor), angle=float(light.angle), **links))
        return
    settings = light.shaderdemo
    if light.type == "AREA":
        if not area_lights.lights_nothing(light, world):  # a size 0 lights nothing, as in EEVEE
            snapshot.local_lights.append(_area_light(ob, light, world, color, group, links))
        return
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
        uid=ob.original.session_uid, light_group=group, diffuse_factor=float(light.diffuse_factor),
        specular_factor=float(light.specular_factor), soft_size=float(light.shadow_soft_size), **links,
    ))


def _area_light(ob, light, world, color, group, links) -> LocalLight:
    """An AREA light: physical in both light units (its form factor is its fall-off), no Blinn-Phong
    highlight in the Lambert models (a Principled material's GGX highlight is drawn)."""
    z_axis = world[:3, 2]
    return LocalLight(
        name=ob.name, kind="AREA", position=world[:3, 3].copy(), axis=-z_axis / np.linalg.norm(z_axis),
        color=color * area_lights.AREA_POWER_SCALE, one_minus_cos_half=POINT_LIGHT_CONE, blend_width=0.0,
        range=float(light.cutoff_distance) if light.use_custom_distance else -1.0, falloff="INVERSE_SQUARE",
        specular_strength=0.0, specular_hardness=1.0, spot_size=2 * np.pi, casts_shadow=bool(light.use_shadow),
        shadow_resolution=int(light.shaderdemo.shadows.resolution), uid=ob.original.session_uid, light_group=group,
        diffuse_factor=float(light.diffuse_factor), specular_factor=float(light.specular_factor),
        **area_lights.area_fields(light, world), **links)


# What a light says that is not drawn, off its default (a default is never warned about): a
# shadow's Filter (EEVEE's: the scene's Shadow filter is used), a spot's Square cone (it is round).
# EEVEE's shadow-map quality settings (resolution limit, jitter) do not change what is shadowed: not warned.
def not_drawn(name: str, light, data) -> list[str]:
    """Warnings naming the light and each property of `light` (the checked values of the light
    datablock `data`) that is not drawn."""
    out = []

    def warn(prop: str, shown: str, what: str, instead: str) -> None:
        out.append(f"light '{name}': {prop} = {shown} ({what}) is not drawn: {instead}")

    shadow = bool(light.use_shadow)  # sun, spot and point lights: their shadow is drawn

    def default(prop: str) -> float:
        return float(data.bl_rna.properties[prop].default)

    # read (so checked at the boundary, a bad value named) whether or not a shadow is drawn
    filter_radius = light.shadow_filter_radius
    if shadow and filter_radius != default("shadow_filter_radius"):
        warn("shadow_filter_radius", f"{filter_radius:g}", "EEVEE's shadow filter",
             "the scene's Shadow filter is used")
    if light.type == "SPOT" and light.use_square:
        warn("use_square", "True", "a square cone", "the cone is round")
    if light.type == "AREA":
        out += area_lights.not_drawn(name, light)
    return out


def _track_target(original, depsgraph) -> np.ndarray | None:
    """World position of the object a Track To / Damped Track / Locked Track constraint aims at."""
    for constraint in original.constraints:
        if constraint.type in {"TRACK_TO", "DAMPED_TRACK", "LOCKED_TRACK"} and constraint.target is not None \
                and constraint.enabled:
            target = constraint.target.evaluated_get(depsgraph)
            return np.array(target.matrix_world.translation, dtype=np.float64)
    return None
