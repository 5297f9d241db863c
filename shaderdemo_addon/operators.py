"""Operators: build a demo scene and switch to it (the original program's effect buttons), and
Add > Mesh > Teapot."""

from __future__ import annotations

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty
from bpy_extras.object_utils import AddObjectHelper, object_data_add

from . import demos, teapot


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


class MESH_OT_shaderdemo_teapot_add(bpy.types.Operator, AddObjectHelper):
    """Add the Utah teapot, tessellated from Newell's Bezier patches"""

    bl_idname = "mesh.shaderdemo_teapot_add"
    bl_label = "Teapot"
    bl_options = {"REGISTER", "UNDO"}

    resolution: IntProperty(name="Resolution", description="Segments along each edge of each of the 32 patches",
                            default=8, min=1, max=teapot.MAX_RESOLUTION, soft_max=24)
    height: FloatProperty(name="Height", description="Height from the bottom to the lid's knob", default=2.0,
                          min=0.001, soft_max=100.0, subtype="DISTANCE", unit="LENGTH")

    def execute(self, context):
        mesh = teapot.teapot_mesh("Teapot", self.resolution, self.height)
        object_data_add(context, mesh, operator=self)
        return {"FINISHED"}


def _add_mesh_menu(self, _context):
    self.layout.operator(MESH_OT_shaderdemo_teapot_add.bl_idname, icon="MESH_UVSPHERE")


CLASSES = (SHADERDEMO_OT_open_demo, MESH_OT_shaderdemo_teapot_add)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_mesh_add.append(_add_mesh_menu)


def unregister() -> None:
    bpy.types.VIEW3D_MT_mesh_add.remove(_add_mesh_menu)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
