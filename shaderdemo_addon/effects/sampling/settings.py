"""The sampling settings (Scene.shaderdemo.sampling): samples per pixel for renders and the viewport."""

from __future__ import annotations

import bpy
from bpy.props import IntProperty

from ..base import Settings, tag_owner
from ...scene.boundary import number

MAX_SAMPLES = 1024


class SamplingSceneSettings(bpy.types.PropertyGroup):
    render_samples: IntProperty(
        name="Render", update=tag_owner, default=8, min=1, max=MAX_SAMPLES, soft_max=64,
        description="Jittered samples per pixel for F12, command-line renders and render_image "
                    "(1: one unjittered sample, aliased edges)")
    viewport_samples: IntProperty(
        name="Viewport", update=tag_owner, default=16, min=1, max=MAX_SAMPLES, soft_max=64,
        description="Samples the Rendered viewport accumulates, one per redraw while nothing changes")


RULES = {"render_samples": number(1, MAX_SAMPLES), "viewport_samples": number(1, MAX_SAMPLES)}


SETTINGS = {"Scene": Settings(SamplingSceneSettings, RULES)}
