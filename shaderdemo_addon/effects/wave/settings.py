"""The wave's settings: an object's wave, the scene's clock."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ..base import Settings, tag_owner
from ...scene.boundary import DEFAULT, MAX_WAVE, MIN_WAVELENGTH, number


class WaveSceneSettings(bpy.types.PropertyGroup):
    clock: EnumProperty(
        name="Wave Clock", update=tag_owner,
        items=(("SCENE", "Scene Time", "Waves follow the frame (frame / fps): they move during playback"),
               ("FREE", "Free Running", "Waves move in the viewport all the time; renders still use scene time")),
        default="SCENE", description="What time drives the waves in the viewport")


class WaveObjectSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Wave", update=tag_owner, default=False,
        description="Displace this object along its local Z by a travelling sine wave (in the vertex shader)")
    height: FloatProperty(
        name="Height", update=tag_owner, default=0.2, soft_min=-2.0, soft_max=2.0, subtype="DISTANCE",
        description="Amplitude of the wave, in object units")
    length: FloatProperty(
        name="Wavelength", update=tag_owner, default=2.0, min=MIN_WAVELENGTH, soft_max=20.0, subtype="DISTANCE",
        description="Distance between two crests, in object units")
    speed: FloatProperty(
        name="Speed", update=tag_owner, default=0.5, soft_min=-10.0, soft_max=10.0,
        description="Waves per second passing a point (negative reverses the direction)")
    direction: EnumProperty(
        name="Direction", update=tag_owner,
        items=(("X", "Along X", "Crests parallel to local Y, travelling along X"),
               ("Y", "Along Y", "Crests parallel to local X, travelling along Y"),
               ("CROSSED", "Both Axes", "The average of the X and Y waves: a crossed pattern"),
               ("RADIAL", "Radial", "Rings around the object's origin")),
        default="X", description="Which way the wave runs, in object space")


OBJECT_RULES = {"height": number(-MAX_WAVE, MAX_WAVE), "length": number(MIN_WAVELENGTH, 1.0e6, DEFAULT), "speed": number(-MAX_WAVE, MAX_WAVE)}


def draw_object(layout, settings, context) -> None:
    layout.active = settings.enabled
    for name in ("height", "length", "speed", "direction"):
        layout.prop(settings, name)
    layout.prop(context.scene.shaderdemo.wave, "clock")


SETTINGS = {"Scene": Settings(WaveSceneSettings),
            "Object": Settings(WaveObjectSettings, OBJECT_RULES, toggle="enabled", draw=draw_object)}
