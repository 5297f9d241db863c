"""Operators: build a demo scene and switch to it (the original program's effect buttons)."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty

from . import demos


def _demo_items(_self, _context):
    return [(demo_id, label, description) for demo_id, (label, description, _builder) in demos.DEMOS.items()]


class SHADERDEMO_OT_open_demo(bpy.types.Operator):
    """Build this effect's demo scene (first time) and switch to it"""

    bl_idname = "shaderdemo.open_demo"
    bl_label = "Open Demo"
    bl_options = {"REGISTER", "UNDO"}

    demo: EnumProperty(name="Demo", items=_demo_items)

    def execute(self, context):
        scene = demos.demo_scene(self.demo)
        if context.window is not None:
            context.window.scene = scene
        self.report({"INFO"}, f"Demo scene '{scene.name}'")
        return {"FINISHED"}


CLASSES = (SHADERDEMO_OT_open_demo,)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister() -> None:
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
