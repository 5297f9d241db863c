"""The wireframe's settings (Scene.shaderdemo.wireframe)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, FloatVectorProperty

from ..base import Settings, tag_owner
from ...scene.boundary import MAX_COLOR, number


class WireframeSceneSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Wireframe", update=tag_owner, default=False, description="Draw the meshes' real edges over the shading")
    color: FloatVectorProperty(
        name="Wire Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.0, 0.0, 0.0),
        description="Colour of the wireframe lines")


SCENE_RULES = {"color": number(0.0, MAX_COLOR)}


SETTINGS = {"Scene": Settings(WireframeSceneSettings, SCENE_RULES, toggle="enabled")}
