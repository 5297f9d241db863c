"""View3D > Sidebar > "Shader Demo": scene, active object, active light and last-frame stats."""

from __future__ import annotations

import bpy

from ..scene import light_units
from ..render import shader_reload
from .engine import ShaderDemoRenderEngine
from ..render.renderer import last_frame_stats


def toggled_section(layout, heading: str, owner, toggle: str, names=()):
    """A headed column: the on/off toggle, then settings greyed out while it is off.
    Returns the settings column for anything more."""
    col = layout.column(heading=heading)
    col.prop(owner, toggle, text="")
    sub = col.column()
    sub.active = getattr(owner, toggle)
    for name in names:
        sub.prop(owner, name)
    return sub


class ShaderDemoPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Shader Demo"


class VIEW3D_PT_shaderdemo_scene(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Shader Demo"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        scene = context.scene
        props = scene.shaderdemo
        if scene.render.engine != ShaderDemoRenderEngine.bl_idname:
            box = layout.box()
            box.label(text="Render engine is not Shader Demo", icon="INFO")
            box.prop(scene.render, "engine")
        errors = last_frame_stats().get("shader_errors", [])
        if errors:  # where a shader edit broke, at a glance; the Last Frame panel has the messages
            box = layout.box()
            first = errors[0]
            where = f"{first['file']}:{first['line']}" if first["line"] else str(first["file"])
            more = f" (+{len(errors) - 1} more)" if len(errors) > 1 else ""
            box.label(text=f"GLSL error at {where}{more}: see Last Frame", icon="ERROR")
        layout.operator_menu_enum("shaderdemo.open_demo", "demo", text="Demo", icon="SCENE_DATA")

        col = layout.column(heading="Lighting")
        col.prop(props, "light_units")
        if light_units.scene_light_units(scene) == light_units.ORIGINAL:
            col.prop(props, "ambient_color")
            col.prop(props, "saturate")
        else:
            rgb, note = light_units.world_color(scene.world)
            col.label(text=f"Ambient from the World: {rgb[0]:.3g}, {rgb[1]:.3g}, {rgb[2]:.3g}",
                      icon="ERROR" if note else "WORLD")

        col = layout.column(heading="Background")
        col.prop(props, "use_background_override", text="Override")
        sub = col.column()
        if props.use_background_override or scene.world is None:
            sub.prop(props, "background_color", text="Color")
        else:
            sub.prop(scene.world, "color", text="World Color")

        col = layout.column(heading="Overlay")
        col.prop(props, "show_wireframe")
        sub = col.column()
        sub.active = props.show_wireframe
        sub.prop(props, "wireframe_color")
        col.prop(props, "show_widgets", text="Light Widgets")
        col.prop(props, "widgets_in_render")

        col = layout.column(heading="Shadows")
        col.prop(props, "shadow_resolution")
        col.prop(props, "shadow_filter")
        col.prop(props, "shadow_cascade_count")
        sub = col.column()
        sub.active = props.shadow_cascade_count > 1
        sub.prop(props, "shadow_cascade_lambda")
        sub.prop(props, "shadow_cascade_blend")
        col.prop(props, "shadow_max_distance")
        col.prop(props, "shadow_bias_constant")
        col.prop(props, "shadow_bias_slope")
        col.prop(props, "shadow_normal_offset")

        toggled_section(layout, "Blur", props, "use_blur",
                        ("blur_downscale", "blur_taps", "blur_sigma", "blur_linear_sampling", "blur_strength"))

        layout.prop(props, "target_format")
        layout.prop(props, "triangle_budget")
        layout.prop(props, "inspect_stage")
        if props.inspect_stage == "SHADOW_MAP":
            layout.prop(props, "inspect_shadow_map")


class VIEW3D_PT_shaderdemo_object(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Active Object"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type in {"MESH", "CURVE", "SURFACE", "FONT", "META"}

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        ob = context.active_object
        settings = ob.shaderdemo
        layout.label(text=ob.name, icon="OBJECT_DATA")
        layout.prop(settings, "shading_model")
        material = ob.active_material
        if material is not None:
            layout.prop(material, "diffuse_color", text="Base Color")
        else:
            layout.label(text="No material: default grey", icon="MATERIAL")

        if settings.shading_model == "CEL":
            box = layout.box()
            box.label(text="Cel Bands", icon="SHADING_RENDERED")
            col = box.column(align=True)
            col.prop(settings, "cel_band_count")
            count = settings.cel_band_count
            for index in range(count):
                row = col.row(align=True)
                if index < count - 1:
                    row.prop(settings, "cel_thresholds", index=index, text="Above")
                else:
                    row.label(text="Below all")
                row.prop(settings, "cel_factors", index=index, text="Factor")
            box.prop(settings, "cel_soft_edges")

        sub = toggled_section(layout, "Outline", settings, "use_outline",
                              ("outline_mode", "outline_color", "outline_width"))
        row = sub.row()
        row.active = settings.outline_mode == "HULL"
        row.prop(settings, "outline_width_mode", expand=True)

        col = layout.column(heading="Shadows")
        col.prop(settings, "cast_shadows", text="Cast")
        col.prop(settings, "receive_shadows", text="Receive")

        toggled_section(layout, "Tessellation", settings, "use_tessellation",
                        ("tess_edge_factor", "tess_inside_factor", "tess_partitioning", "tess_surface"))

        sub = toggled_section(layout, "Wave", settings, "use_wave",
                              ("wave_height", "wave_length", "wave_speed", "wave_direction"))
        sub.prop(context.scene.shaderdemo, "wave_clock")


class VIEW3D_PT_shaderdemo_light(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Active Light"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == "LIGHT"

    def draw(self, context):
        layout = self.layout
        layout.use_property_split = True
        layout.use_property_decorate = False
        light = context.active_object.data
        layout.row().prop(light, "type", expand=True)
        if light.type not in {"SUN", "SPOT", "POINT"}:
            layout.label(text="Shader Demo draws Sun, Spot and Point lights", icon="INFO")
            return
        col = layout.column()
        col.prop(light, "color")
        col.prop(light, "energy", text="Strength" if light.type == "SUN" else "Power")
        if light.type == "SPOT":
            col = layout.column(heading="Cone")
            col.prop(light, "spot_size", text="Size")
            col.prop(light, "spot_blend", text="Blend")
        if light.type in {"SPOT", "POINT"}:
            settings = light.shaderdemo
            col = layout.column(heading="Range")
            col.prop(light, "use_custom_distance", text="Custom Distance")
            sub = col.column()
            sub.active = light.use_custom_distance
            sub.prop(light, "cutoff_distance", text="Distance")
            col.prop(settings, "falloff")
            col.prop(light, "shadow_soft_size", text="Radius")
            toggled_section(layout, "Specular", settings, "use_specular", ("specular_strength", "specular_hardness"))
        col = layout.column(heading="Shadow")
        col.prop(light, "use_shadow", text="Cast")
        if light.type in {"SUN", "SPOT"}:
            sub = col.column()
            sub.active = light.use_shadow
            sub.prop(light.shaderdemo, "shadow_resolution")
        else:
            col.label(text="Point lights cast no shadow map here", icon="INFO")


class VIEW3D_PT_shaderdemo_stats(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Last Frame"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        stats = last_frame_stats()
        if not stats:
            layout.label(text="No frame drawn yet")
            return
        width, height = stats["size"]
        col = layout.column(align=True)
        col.label(text=f"{width} x {height}  {stats['total_ms']:.1f} ms")
        col.label(text=f"{stats['triangles']:,} triangles, {stats['draw_calls']} draws")
        memory = sum(t["bytes"] for t in stats["textures"]) / 2**20
        col.label(text=f"{len(stats['textures'])} targets, {memory:.1f} MiB")
        cached = stats.get("cached", {})
        redone = ", ".join(f"{kind} {len(stats[kind])}" for kind in ("extracted", "uploaded", "tessellated")
                           if stats.get(kind))
        col.label(text=f"Cache: {cached.get('meshes', 0)} meshes, {cached.get('shadow_maps', 0)} shadow maps; "
                       f"{redone or 'no static work'}")
        col.label(text="Can show: " + ", ".join(s.replace("_", " ").title() for s in stats.get("stages", [])))
        box = layout.box()
        for name in stats["passes"]:
            row = box.row()
            row.label(text=name)
            row.label(text=f"{stats['ms'][name]:.2f} ms")
        for shadow in stats.get("shadow_maps", []):
            levels = shadow.get("cascades", [])
            kind = f"{len(levels)} cascades" if levels else "1 map"
            state = "rendered" if shadow["rendered"] else "re-used"
            col = layout.column(align=True)
            col.label(text=f"{shadow['light']}: {kind}, {shadow['size'][0]} x {shadow['size'][1]}, {state}",
                      icon="LIGHT_SUN" if levels else "LIGHT_SPOT")
            for level in levels:
                ms = f", {level['ms']:.2f} ms" if level["ms"] is not None else ""
                col.label(text=f"  {level['index']}: {level['from']:.3g} - {level['to']:.3g}, texel "
                               f"{level['texel_world']:.3g}, {level['casters']} casters{ms}")
        for note in stats.get("skipped", []):
            layout.label(text=f"{note['object']}: {note['reason']}", icon="ERROR")
        shader_warnings = draw_shader_errors(layout, stats.get("shader_errors", []))
        for warning in stats.get("warnings", []):
            if warning not in shader_warnings:
                layout.label(text=warning, icon="ERROR")


def draw_shader_errors(layout, errors) -> set[str]:
    """A box per GLSL problem: file and line, the driver's message, which shaders keep what.
    Returns the warning lines it showed (the stats' `warnings` repeat them)."""
    for error in errors:
        box = layout.box()
        col = box.column(align=True)
        where = error["file"] or "(unknown file)"
        if error["line"]:
            where += f", line {error['line']}" + (f", column {error['column']}" if error["column"] else "")
        col.label(text=where, icon="ERROR" if error["severity"] == "error" else "INFO")
        col.label(text=error["message"])
        col.label(text=f"{', '.join(error['shaders'])}: {error['keeps']}")
    return {error["warning"] for error in errors}


class VIEW3D_PT_shaderdemo_shaders(ShaderDemoPanel, bpy.types.Panel):
    """Where the GLSL comes from, and live editing."""

    bl_label = "Shaders"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        folder, source = shader_reload.configured_folder()
        col = layout.column(align=True)
        if folder:
            col.label(text=f"Folder ({source}):", icon="FILE_FOLDER")
            col.label(text=folder)
        else:
            col.label(text="The add-on's own shaders", icon="FILE_FOLDER")
            col.label(text="Set Preferences > Add-ons > Shader Demo > Shader Folder")
            col.label(text=f"(or {shader_reload.ENV_VAR}) to edit copies")
        row = layout.row(align=True)
        row.operator("shaderdemo.copy_shaders", icon="DUPLICATE")
        row.operator("shaderdemo.reload_shaders", text="Reload", icon="FILE_REFRESH")
        layout.label(text="Saved files reload on the next frame", icon="INFO")


class PropertiesPanel:
    """The same settings in the Properties editor, where Blender users look for an engine's options."""

    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    COMPAT_ENGINES = {ShaderDemoRenderEngine.bl_idname}

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES and cls.poll_data(context)

    @classmethod
    def poll_data(cls, context):
        return True


class RENDER_PT_shaderdemo(PropertiesPanel, bpy.types.Panel):
    bl_label = "Shader Demo"
    bl_context = "render"
    draw = VIEW3D_PT_shaderdemo_scene.draw


class OBJECT_PT_shaderdemo(PropertiesPanel, bpy.types.Panel):
    bl_label = "Shader Demo"
    bl_context = "object"
    draw = VIEW3D_PT_shaderdemo_object.draw

    @classmethod
    def poll_data(cls, context):
        return VIEW3D_PT_shaderdemo_object.poll(context)


class DATA_PT_shaderdemo_light(PropertiesPanel, bpy.types.Panel):
    bl_label = "Shader Demo"
    bl_context = "data"
    draw = VIEW3D_PT_shaderdemo_light.draw

    @classmethod
    def poll_data(cls, context):
        return VIEW3D_PT_shaderdemo_light.poll(context)


CLASSES = (VIEW3D_PT_shaderdemo_scene, VIEW3D_PT_shaderdemo_object, VIEW3D_PT_shaderdemo_light,
           VIEW3D_PT_shaderdemo_stats, VIEW3D_PT_shaderdemo_shaders, RENDER_PT_shaderdemo, OBJECT_PT_shaderdemo, DATA_PT_shaderdemo_light)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister() -> None:
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
