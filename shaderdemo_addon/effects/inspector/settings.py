"""The pass inspector's settings (Scene.shaderdemo.inspector)."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, IntProperty

from ..base import Settings, tag_owner
from . import STAGES  # imported by the package after STAGES


class InspectorSceneSettings(bpy.types.PropertyGroup):
    stage: EnumProperty(
        name="Show", update=tag_owner, default="FINAL",
        items=[(stage, info.label, info.description) for stage, info in STAGES.items()],
        description="Show the final image or one intermediate target of the frame (pass inspector)")
    shadow_map: IntProperty(
        name="Map", update=tag_owner, default=1, min=1, max=4,
        description="Which shadow-casting light's map the Shadow Map stage shows (in the order of the stats)")




def draw_scene(layout, settings, _context) -> None:
    layout.prop(settings, "stage")
    if settings.stage == "SHADOW_MAP":
        layout.prop(settings, "shadow_map")


SETTINGS = {"Scene": Settings(InspectorSceneSettings, draw=draw_scene)}
