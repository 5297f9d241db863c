"""The pass inspector's settings (Scene.shaderdemo.inspector)."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from ..base import Settings, tag_owner
from ...scene.boundary import ANY
from . import STAGES  # imported by the package after STAGES
from .shown_pass import ITEMS, LIGHT_GROUP, SHADOW_FACTOR


class InspectorSceneSettings(bpy.types.PropertyGroup):
    stage: EnumProperty(
        name="Show", update=tag_owner, default="FINAL",
        items=[(stage, info.label, info.description) for stage, info in STAGES.items()],
        description="Show the final image or one intermediate target of the frame (pass inspector)")
    shadow_map: IntProperty(
        name="Map", update=tag_owner, default=1, min=1, max=4,
        description="Which shadow-casting light's map the Shadow Map stage shows (in the order of the stats)")
    render_pass: EnumProperty(
        name="Pass", update=tag_owner, default="DEPTH", items=ITEMS,
        description="Which render pass the Render Pass stage shows (made for the view even when the view "
                    "layer does not ask for it)")
    light_group: StringProperty(
        name="Light Group", update=tag_owner, default="",
        description="The view layer's light group whose Combined_<group> pass the Light Group choice shows")


RULES = {"stage": ANY, "render_pass": ANY}  # enums: a value not among the items (an ID property) is the default


def draw_scene(layout, settings, context) -> None:
    """Show, then its choices, each greyed out unless the shown stage uses it."""
    layout.prop(settings, "stage")
    render_pass = settings.stage == "RENDER_PASS"
    row = layout.row()
    row.active = render_pass
    row.prop(settings, "render_pass")
    row = layout.row()
    row.active = settings.stage == "SHADOW_MAP" or (render_pass and settings.render_pass == SHADOW_FACTOR)
    row.prop(settings, "shadow_map")
    row = layout.row()
    row.active = render_pass and settings.render_pass == LIGHT_GROUP
    view_layer = getattr(context, "view_layer", None)
    if view_layer is not None and hasattr(view_layer, "lightgroups"):
        row.prop_search(settings, "light_group", view_layer, "lightgroups")  # the view layer's groups to pick
    else:
        row.prop(settings, "light_group")


SETTINGS = {"Scene": Settings(InspectorSceneSettings, rules=RULES, draw=draw_scene)}
