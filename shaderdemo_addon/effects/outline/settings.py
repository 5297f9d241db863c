"""The outline's settings (Object.shaderdemo.outline): the hull or the screen-space pass."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number


class OutlineObjectSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Outline", update=tag_owner, default=False, description="Draw a coloured outline around this object")
    color: FloatVectorProperty(
        name="Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.02, 0.02, 0.02),
        description="Colour of the outline")
    width: FloatProperty(
        name="Width", update=tag_owner, default=0.03, min=0.0, soft_max=10.0,
        description="Outline width: world units or pixels, as Width Mode says")
    width_mode: EnumProperty(
        name="Width Mode", update=tag_owner,
        items=(("WORLD", "World", "Width in world units: thinner with distance, like a shell"),
               ("PIXELS", "Pixels", "Width in screen pixels, the same at any distance")),
        default="WORLD", description="What the outline width is measured in")
    mode: EnumProperty(
        name="Method", update=tag_owner,
        items=(("HULL", "Inverted Hull", "The original's hull: vertices pushed out along smoothed normals, "
                                         "front faces culled; one extra draw of the same buffers"),
               ("SCREEN", "Screen Space", "A post pass on depth and normal discontinuities of the frame; "
                                          "also outlines inner creases")),
        default="HULL", description="How the outline is made")


OBJECT_RULES = {"color": number(0.0, MAX_COLOR), "width": number(0.0, 1.0e3)}


def draw_object(layout, settings, _context) -> None:
    layout.active = settings.enabled
    for name in ("mode", "color", "width"):
        layout.prop(settings, name)
    row = layout.row()
    row.active = settings.mode == "HULL"
    row.prop(settings, "width_mode", expand=True)


SETTINGS = {"Object": Settings(OutlineObjectSettings, OBJECT_RULES, toggle="enabled", draw=draw_object)}
