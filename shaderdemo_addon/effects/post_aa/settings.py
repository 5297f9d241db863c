"""The post AA's settings (Scene.shaderdemo.post_aa)."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty

from ..base import Settings, tag_owner


class PostAASceneSettings(bpy.types.PropertyGroup):
    enabled: BoolProperty(
        name="Post Anti-Aliasing", update=tag_owner, default=False,
        description="FXAA over the finished frame: smooths stair-stepped edges at one sample per pixel "
                    "(F12 and the viewport)")
    quality: EnumProperty(
        name="Quality", update=tag_owner,
        items=(("LOW", "Low", "5 search steps, only strong edges (FXAA preset 12)"),
               ("MEDIUM", "Medium", "12 search steps (FXAA preset 29)"),
               ("HIGH", "High", "12 finer search steps, fainter edges too (FXAA preset 39)")),
        default="MEDIUM", description="How far along an edge FXAA searches and how faint an edge it treats")


SETTINGS = {"Scene": Settings(PostAASceneSettings, toggle="enabled")}
