"""Operators: build a demo scene and switch to it (the original program's effect buttons),
Add > Mesh > Teapot, and the shader folder's Copy Shaders for Editing / Reload Shaders."""

from __future__ import annotations

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty
from bpy_extras.object_utils import AddObjectHelper, object_data_add

from . import demos
from . import shader_reload
from ..scene import teapot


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


class SHADERDEMO_OT_copy_shaders(bpy.types.Operator):
    """Copy the add-on's GLSL files into the shader folder, to edit them while Blender runs (the
    copies override the add-on's files by name and reload when saved)"""

    bl_idname = "shaderdemo.copy_shaders"
    bl_label = "Copy Shaders for Editing"
    bl_options = {"REGISTER"}

    directory: StringProperty(
        name="Folder", subtype="DIR_PATH",
        description="Where to copy them (empty: the Shader Folder preference, else SHADERDEMO_SHADER_DIR)")
    overwrite: BoolProperty(
        name="Overwrite", default=False, description="Replace files already in the folder (your edits are lost)")

    def invoke(self, context, _event):
        if self.directory or shader_reload.configured_folder()[0]:
            return self.execute(context)
        context.window_manager.fileselect_add(self)  # no folder set yet: ask for one
        return {"RUNNING_MODAL"}

    def execute(self, context):
        configured, source = shader_reload.configured_folder()
        folder = bpy.path.abspath(self.directory) if self.directory else configured
        if not folder:
            self.report({"ERROR"}, "No shader folder: set Preferences > Add-ons > Shader Demo > Shader Folder "
                                   f"(or {shader_reload.ENV_VAR}), or pass directory=")
            return {"CANCELLED"}
        try:
            copied, kept = shader_reload.copy_shaders(folder, self.overwrite)
        except OSError as error:
            self.report({"ERROR"}, f"Could not copy the shaders to '{folder}': {error.strerror or error}")
            return {"CANCELLED"}
        message = f"Copied {len(copied)} shader files to '{folder}'"
        if kept:
            message += f", kept {len(kept)} already there"
        if not configured and shader_reload.set_preference_folder(folder):
            message += " (now the Shader Folder)"
        elif configured and not shader_reload.same_folder(folder, configured):
            message += f"; the folder in use is still '{configured}' ({source})"
        self.report({"INFO"}, message)
        shader_reload.tag_viewports()
        return {"FINISHED"}


class SHADERDEMO_OT_reload_shaders(bpy.types.Operator):
    """Rebuild every shader from its files now (changed files also reload by themselves)"""

    bl_idname = "shaderdemo.reload_shaders"
    bl_label = "Reload Shaders"
    bl_options = {"REGISTER"}

    def execute(self, _context):
        shader_reload.reload_shaders()
        self.report({"INFO"}, "Shaders rebuild on the next frame; errors show in the Last Frame panel")
        return {"FINISHED"}


def _add_mesh_menu(self, _context):
    self.layout.operator(MESH_OT_shaderdemo_teapot_add.bl_idname, icon="MESH_UVSPHERE")


CLASSES = (SHADERDEMO_OT_open_demo, MESH_OT_shaderdemo_teapot_add, SHADERDEMO_OT_copy_shaders,
           SHADERDEMO_OT_reload_shaders)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.VIEW3D_MT_mesh_add.append(_add_mesh_menu)


def unregister() -> None:
    bpy.types.VIEW3D_MT_mesh_add.remove(_add_mesh_menu)
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
