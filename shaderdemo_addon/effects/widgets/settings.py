"""The light widgets' settings (Scene.shaderdemo.widgets)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty

from ..base import Settings, tag_owner


class WidgetsSceneSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Widgets", update=tag_owner, default=True,
        description="Draw light widgets in the viewport: spot aim with marks and cone rim, sun arrows")
    in_render: BoolProperty(
        name="Widgets in Render", update=tag_owner, default=False,
        description="Draw the light widgets in F12 and command-line renders too")




def draw_scene(layout, settings, _context) -> None:
    layout.prop(settings, "in_render")  # not greyed with the viewport toggle: renders have their own


SETTINGS = {"Scene": Settings(WidgetsSceneSettings, toggle="enabled", draw=draw_scene)}
