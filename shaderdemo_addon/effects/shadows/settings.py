"""Shadow settings: the scene's maps, what an object casts and receives, a light's resolution."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_BIAS, number


class ShadowsSceneSettings(bpy.types.PropertyGroup):
    resolution: EnumProperty(
        name="Shadow Map", update=tag_owner,
        items=(("512", "512", ""), ("1024", "1024", ""), ("2048", "2048", ""), ("4096", "4096", "")),
        default="2048", description="Resolution of each light's shadow map; a sun's cascades share it (two: half "
                                    "each, three or four: a quarter each)")
    filter: EnumProperty(
        name="Filter", update=tag_owner,
        items=(("NONE", "None", "One comparison: hard, aliased edges (the original)"),
               ("PCF3", "PCF 3x3", "Percentage-closer filtering over 3x3 texels"),
               ("PCF5", "PCF 5x5", "Percentage-closer filtering over 5x5 texels: softer"),
               ("POISSON", "Poisson Disc", "12 comparisons on a Poisson disc")),
        default="PCF3", description="How shadow edges are filtered")
    cascade_count: IntProperty(
        name="Cascades", update=tag_owner, default=4, min=1, max=4,
        description="Shadow maps per sun, each covering a range of distances from the camera (nearer ones "
                    "finer), all fitted to what the camera sees and sharing the sun's shadow map")
    cascade_lambda: FloatProperty(
        name="Split Lambda", update=tag_owner, default=0.75, min=0.0, max=1.0, subtype="FACTOR",
        description="Where the cascades split: 0 evenly in distance, 1 logarithmically (more texels near the "
                    "camera); the practical split scheme mixes the two")
    cascade_blend: FloatProperty(
        name="Cascade Blend", update=tag_owner, default=0.1, min=0.0, max=0.5, subtype="FACTOR",
        description="Share of each cascade's range, at its far end, over which it fades into the next one "
                    "(0: a hard switch, and the bands' second lookup is not compiled in)")
    max_distance: FloatProperty(
        name="Max Distance", update=tag_owner, default=0.0, min=0.0, soft_max=1000.0, subtype="DISTANCE",
        description="Farthest a sun's shadows reach from the camera (0: the camera's clip end); surfaces beyond "
                    "are lit")
    bias_constant: FloatProperty(
        name="Constant Bias", update=tag_owner, default=1.0, min=0.0, soft_max=10.0,
        description="Depth bias in shadow-map texels (against acne on surfaces facing the light)")
    bias_slope: FloatProperty(
        name="Slope Bias", update=tag_owner, default=1.5, min=0.0, soft_max=10.0,
        description="Extra depth bias in texels per unit of tan(angle to the light) (against acne at grazing angles)")
    normal_offset: FloatProperty(
        name="Normal Offset", update=tag_owner, default=1.0, min=0.0, soft_max=10.0,
        description="Look shadows up this many texels off the surface along its normal, more at grazing angles")


class ShadowsObjectSettings(bpy.types.PropertyGroup):
    cast: BoolProperty(
        name="Cast Shadows", update=tag_owner, default=True, description="This object casts shadows")
    receive: BoolProperty(
        name="Receive Shadows", update=tag_owner, default=True, description="Shadows fall on this object")


class ShadowsLightSettings(bpy.types.PropertyGroup):
    resolution: EnumProperty(
        name="Shadow Map", update=tag_owner,
        items=(("0", "Scene", "The scene's shadow-map resolution"), ("512", "512", ""), ("1024", "1024", ""),
               ("2048", "2048", ""), ("4096", "4096", "")),
        default="0", description="This light's shadow-map resolution")


SCENE_RULES = {"bias_constant": number(0.0, MAX_BIAS), "bias_slope": number(0.0, MAX_BIAS), "normal_offset": number(0.0, MAX_BIAS)}


def draw_scene(layout, settings, _context) -> None:
    layout.prop(settings, "resolution")
    layout.prop(settings, "filter")
    layout.prop(settings, "cascade_count")
    sub = layout.column()
    sub.active = settings.cascade_count > 1
    sub.prop(settings, "cascade_lambda")
    sub.prop(settings, "cascade_blend")
    for name in ("max_distance", "bias_constant", "bias_slope", "normal_offset"):
        layout.prop(settings, name)


def draw_object(layout, settings, _context) -> None:
    col = layout.column(heading="Shadows")
    col.prop(settings, "cast", text="Cast")
    col.prop(settings, "receive", text="Receive")


def draw_light(layout, settings, context) -> None:
    light = settings.id_data
    layout.prop(light, "use_shadow", text="Cast")
    sub = layout.column()
    sub.active = light.use_shadow
    sub.prop(settings, "resolution")


def shadow_light(_context, light) -> bool:
    return light.type in {"SUN", "SPOT", "POINT", "AREA"}  # every kind casts its shadow (a point's and an area's: six faces)


SETTINGS = {"Scene": Settings(ShadowsSceneSettings, SCENE_RULES, draw=draw_scene),
            "Object": Settings(ShadowsObjectSettings, draw=draw_object),
            "Light": Settings(ShadowsLightSettings, poll=shadow_light, draw=draw_light)}
