"""The blur's settings (Scene.shaderdemo.blur)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ..base import Settings, tag_owner
from ...scene.boundary import number


class BlurSceneSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Blur", update=tag_owner, default=False,
        description="Gaussian blur of the whole frame (downscale, horizontal, vertical, upscale, composite)")
    downscale: EnumProperty(
        name="Downscale", update=tag_owner,
        items=(("1", "Full", "Blur at full resolution"),
               ("2", "1/2", "Blur at half resolution (the original)"),
               ("4", "1/4", "Blur at quarter resolution")),
        default="2", description="Resolution the blur passes run at; the result is upscaled bilinearly")
    taps: EnumProperty(
        name="Taps", update=tag_owner,
        items=(("5", "5", "5-tap kernel"), ("9", "9", "9-tap kernel (the original)"),
               ("13", "13", "13-tap kernel"), ("25", "25", "25-tap kernel")),
        default="9", description="Kernel width of each separable pass, in blur-resolution texels")
    sigma: FloatProperty(
        name="Sigma", update=tag_owner, default=3.0, min=0.0, soft_max=20.0,
        description="Standard deviation of the Gaussian, in full-resolution pixels")
    linear_sampling: BoolProperty(
        name="Linear Sampling", update=tag_owner, default=False,
        description="Let one bilinear fetch take two taps: the same kernel with about half the fetches")
    strength: FloatProperty(
        name="Mix", update=tag_owner, default=1.0, min=0.0, max=1.0, subtype="FACTOR",
        description="How much of the blurred frame is composited over the sharp one")


SCENE_RULES = {"sigma": number(0.0, 1.0e3), "strength": number(0.0, 1.0)}


SETTINGS = {"Scene": Settings(BlurSceneSettings, SCENE_RULES, toggle="enabled")}
