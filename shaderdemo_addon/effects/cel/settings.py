"""Cel shading's settings (Object.shaderdemo.cel), used when the object's Shading is Cel."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, FloatVectorProperty, IntProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number


class CelObjectSettings(bpy.types.PropertyGroup):
    band_count: IntProperty(
        name="Bands", update=tag_owner, default=4, min=1, max=8,
        description="Number of cel bands (one more than the thresholds used)")
    thresholds: FloatVectorProperty(
        name="Thresholds", update=tag_owner, size=7, min=0.0, max=1.0,
        default=(0.95, 0.5, 0.05, 0.0, 0.0, 0.0, 0.0),
        description="Light intensity a texel must exceed (>) for each band, from the top band down")
    factors: FloatVectorProperty(
        name="Factors", update=tag_owner, size=8, min=0.0, soft_max=1.0,
        default=(1.0, 0.7, 0.35, 0.2, 0.2, 0.2, 0.2, 0.2),
        description="Brightness of each band, top band first; the last used one is below every threshold")
    soft_edges: BoolProperty(
        name="Soft Edges", update=tag_owner, default=False,
        description="Blend band edges over about a pixel (screen-space derivative) to remove stair-steps")


OBJECT_RULES = {"thresholds": number(0.0, 1.0), "factors": number(0.0, MAX_COLOR)}


def draw_object(layout, settings, _context) -> None:
    col = layout.column(align=True)
    col.prop(settings, "band_count")
    count = settings.band_count
    for index in range(count):
        row = col.row(align=True)
        if index < count - 1:
            row.prop(settings, "thresholds", index=index, text="Above")
        else:
            row.label(text="Below all")
        row.prop(settings, "factors", index=index, text="Factor")
    layout.prop(settings, "soft_edges")


def cel_shaded(_context, ob) -> bool:
    return ob.shaderdemo.shading_model == "CEL"


SETTINGS = {"Object": Settings(CelObjectSettings, OBJECT_RULES, poll=cel_shaded, draw=draw_object)}
