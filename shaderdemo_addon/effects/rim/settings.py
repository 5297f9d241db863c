"""The rim light's settings (Object.shaderdemo.rim)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, FloatProperty, FloatVectorProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number

MIN_POWER, MAX_POWER = 0.05, 64.0  # t^power: a power of 0 would make pow(0, 0), undefined in GLSL
MAX_STRENGTH = 1.0e4


class RimObjectSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Rim Light", update=tag_owner, default=False,
        description="Add a band of colour along this object's silhouette, where its surface turns away "
                    "from the viewer (Lit, Unlit and Cel shading)")
    color: FloatVectorProperty(
        name="Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(1.0, 1.0, 1.0),
        description="Colour of the rim light")
    strength: FloatProperty(
        name="Strength", update=tag_owner, default=1.0, min=0.0, soft_max=10.0, max=MAX_STRENGTH,
        description="Brightness of the rim at the silhouette")
    width: FloatProperty(
        name="Width", update=tag_owner, default=0.4, min=0.0, max=1.0, subtype="FACTOR",
        description="How far the rim reaches in from the silhouette, as a part of 1 - N.V: 1 covers the whole "
                    "surface (a Fresnel term), 0 none")
    power: FloatProperty(
        name="Power", update=tag_owner, default=2.0, min=MIN_POWER, max=MAX_POWER, soft_max=8.0,
        description="How the rim fades towards its inner edge: 1 linear, higher keeps it thinner and sharper")


OBJECT_RULES = {"color": number(0.0, MAX_COLOR), "strength": number(0.0, MAX_STRENGTH),
                "width": number(0.0, 1.0), "power": number(MIN_POWER, MAX_POWER)}

SETTINGS = {"Object": Settings(RimObjectSettings, OBJECT_RULES, toggle="enabled")}
