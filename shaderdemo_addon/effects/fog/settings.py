"""The depth fog's settings (Scene.shaderdemo.fog)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number

MAX_DISTANCE = 1.0e6


class FogSceneSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Depth Fog", update=tag_owner, default=False,
        description="Blend a fog colour over the frame by each pixel's distance from the camera")
    color: FloatVectorProperty(
        name="Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.5, 0.6, 0.7),
        description="Colour of the fog (linear)")
    start: FloatProperty(
        name="Start", update=tag_owner, default=5.0, min=0.0, soft_max=100.0, subtype="DISTANCE",
        description="View distance where the fog begins")
    end: FloatProperty(
        name="End", update=tag_owner, default=50.0, min=0.0, soft_max=1000.0, subtype="DISTANCE",
        description="View distance where the fog is full (Linear) or 95 % (Exponential)")
    falloff: EnumProperty(
        name="Falloff", update=tag_owner,
        items=(("LINEAR", "Linear", "Fog grows evenly from Start to End"),
               ("EXPONENTIAL", "Exponential", "Fog grows as 1 - exp(-3 t), t = 0 at Start and 1 at End")),
        default="LINEAR", description="How the fog grows with distance")
    density: FloatProperty(
        name="Density", update=tag_owner, default=1.0, min=0.0, max=1.0, subtype="FACTOR",
        description="Most of the frame the fog covers (its opacity at full fog)")
    background: BoolProperty(
        name="Fog Background", update=tag_owner, default=True,
        description="The background (where nothing is drawn) is at full fog, as a sky far away")


SCENE_RULES = {"color": number(0.0, MAX_COLOR), "start": number(0.0, MAX_DISTANCE), "end": number(0.0, MAX_DISTANCE),
               "density": number(0.0, 1.0)}


SETTINGS = {"Scene": Settings(FogSceneSettings, SCENE_RULES, toggle="enabled")}
