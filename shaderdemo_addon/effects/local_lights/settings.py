"""Spot and point lights' settings (Light.shaderdemo.local_lights): fall-off and specular."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_SPECULAR, number


class LocalLightsLightSettings(bpy.types.PropertyGroup):
    falloff: EnumProperty(
        name="Fall-off", update=tag_owner,
        items=(("ORIGINAL", "Original", "1 - smoothstep(0, range, distance), the original's fall-off (no decay "
                                        "without a custom distance)", 0),
               ("INVERSE_SQUARE", "Inverse Square", "Physical 1/distance^2, ending smoothly at the custom distance",
                1),
               ("UNITS", "Light Units", "The scene's Light Units decide: Inverse Square in Blender units, Original "
                                        "in Original units", 2)),
        default="UNITS", description="How a spot or point light fades with distance")
    use_specular: BoolProperty(
        name="Specular", update=tag_owner, default=False, description="Add a Blinn-Phong highlight from this light")
    specular_strength: FloatProperty(
        name="Strength", update=tag_owner, default=0.5, min=0.0, soft_max=4.0,
        description="Brightness of the highlight")
    specular_hardness: FloatProperty(
        name="Hardness", update=tag_owner, default=32.0, min=1.0, soft_max=512.0,
        description="Blinn-Phong exponent: higher is a smaller, sharper highlight")


LIGHT_RULES = {"specular_strength": number(0.0, MAX_SPECULAR), "specular_hardness": number(1.0, MAX_SPECULAR)}


def draw_light(layout, settings, _context) -> None:
    light = settings.id_data
    col = layout.column(heading="Range")
    col.prop(light, "use_custom_distance", text="Custom Distance")
    sub = col.column()
    sub.active = light.use_custom_distance
    sub.prop(light, "cutoff_distance", text="Distance")
    col.prop(settings, "falloff")
    col.prop(light, "shadow_soft_size", text="Radius")
    col = layout.column(heading="Specular")
    col.prop(settings, "use_specular", text="")
    sub = col.column()
    sub.active = settings.use_specular
    sub.prop(settings, "specular_strength")
    sub.prop(settings, "specular_hardness")


def local_light(_context, light) -> bool:
    return light.type in {"SPOT", "POINT"}


SETTINGS = {"Light": Settings(LocalLightsLightSettings, LIGHT_RULES, poll=local_light, draw=draw_light)}
