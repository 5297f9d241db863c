"""View3D > Sidebar > "Shader Demo": scene, active object, active light and last-frame stats."""

from __future__ import annotations

import bpy

from . import ENGINE_ID, shader_reload
from ..effects import EFFECTS
from ..scene import boundary, light_units
from ..scene.materials import material_look, shown_color_socket
from ..render.renderer import last_frame_stats


def property_layout(panel):
    """The panel's layout with labels beside the values and no animate dots, as Blender's own panels."""
    layout = panel.layout
    layout.use_property_split = True
    layout.use_property_decorate = False
    return layout


class ShaderDemoPanel:
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "Shader Demo"


class VIEW3D_PT_shaderdemo_scene(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Shader Demo"

    def draw(self, context):
        layout = property_layout(self)
        scene = context.scene
        props = scene.shaderdemo
        if scene.render.engine != ENGINE_ID:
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
        col.prop(scene.eevee, "light_threshold")  # EEVEE's: where a light without a distance ends (light_reach.py)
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
        if scene.world is not None:
            draw_light_group(col, scene.world, context)

        layout.prop(props, "target_format")


class VIEW3D_PT_shaderdemo_object(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Active Object"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type in {"MESH", "CURVE", "SURFACE", "FONT", "META"}

    def draw(self, context):
        layout = property_layout(self)
        ob = context.active_object
        settings = ob.shaderdemo
        layout.label(text=ob.name, icon="OBJECT_DATA")
        layout.prop(settings, "shading_model")
        draw_light_group(layout, ob, context)
        draw_material(layout, ob.active_material)


def draw_light_group(layout, owner, context) -> None:
    """An object's, light's or World's Light Group (its Combined_<group> pass), one of the view layer's."""
    layout.prop_search(owner, "lightgroup", context.view_layer, "lightgroups", text="Light Group",
                       results_are_suggestions=True)


def draw_material(layout, material) -> None:
    """What the active material gives our shaders (scene/materials.py), and its colour to edit where it
    is one constant: the shader node's input, or the Viewport Display colour when that is what is used."""
    if material is None:
        layout.label(text="No material: default grey", icon="MATERIAL")
        return
    report = boundary.Report()
    look = material_look(material, report)
    layout.label(text=f"{material.name}: {look.source}", icon="MATERIAL")
    socket = shown_color_socket(material)
    if socket is not None:
        layout.prop(socket, "default_value", text=socket.name)
    elif look.source.startswith("Viewport Display"):
        layout.prop(material, "diffuse_color", text="Viewport Display")
    if look.bsdf is not None:  # drawn in the Blender light units (docs/manual.md, "Principled shading")
        b = look.bsdf
        layout.label(text=f"Principled: metallic {b.metallic:.3g}, roughness {b.roughness:.3g}, IOR {b.ior:.3g}, "
                          f"specular {b.specular_level:.3g}" + (f", transmission {b.transmission:.3g}" if b.transmission else ""))
    if any(look.emission):
        layout.label(text="Emission {:.3g}, {:.3g}, {:.3g}".format(*look.emission))
    if look.blend in {"CLIP", "BLEND"} or look.base_color[3] < 1.0 or look.alpha_from_image:
        alpha = "from the image" if look.alpha_from_image else f"{look.base_color[3]:.3g}"
        method = {"OPAQUE": "opaque", "CLIP": "Alpha Clip", "HASHED": "Dithered", "BLEND": "Blended"}[look.blend]
        layout.label(text=f"Alpha {alpha}: {method}")
    for warning in report.warnings:
        layout.label(text=warning, icon="ERROR")


class VIEW3D_PT_shaderdemo_light(ShaderDemoPanel, bpy.types.Panel):
    bl_label = "Active Light"
    bl_parent_id = "VIEW3D_PT_shaderdemo_scene"

    @classmethod
    def poll(cls, context):
        ob = context.active_object
        return ob is not None and ob.type == "LIGHT"

    def draw(self, context):
        layout = property_layout(self)
        light = context.active_object.data
        layout.row().prop(light, "type", expand=True)
        if light.type not in {"SUN", "SPOT", "POINT"}:
            layout.label(text="Shader Demo draws Sun, Spot and Point lights", icon="INFO")
            return
        col = layout.column()
        col.prop(light, "color")
        col.prop(light, "energy", text="Strength" if light.type == "SUN" else "Power")
        draw_light_group(layout, context.active_object, context)
        if light.type == "SPOT":
            col = layout.column(heading="Cone")
            col.prop(light, "spot_size", text="Size")
            col.prop(light, "spot_blend", text="Blend")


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
        if "samples" in stats:
            cancelled = ", cancelled" if stats.get("samples_cancelled") else ""
            col.label(text=f"Samples {stats['samples']} / {stats['samples_target']}{cancelled}")
        col.label(text=f"{stats['triangles']:,} triangles, {stats['draw_calls']} draws an image")
        memory = sum(t["bytes"] for t in stats["textures"]) / 2**20
        col.label(text=f"{len(stats['textures'])} targets, {memory:.1f} MiB")
        cached = stats.get("cached", {})
        redone = ", ".join(f"{kind} {len(stats[kind])}" for kind in ("extracted", "uploaded", "tessellated")
                           if stats.get(kind))
        col.label(text=f"Cache: {cached.get('meshes', 0)} meshes, {cached.get('shadow_maps', 0)} shadow maps; "
                       f"{redone or 'no static work'}")
        col.label(text=f"{stats.get('objects', 0)} objects, {len(stats.get('holdouts', []))} holdouts, "
                       f"{len(stats.get('hidden_from_camera', []))} hidden from the camera; lights drawn: "
                       f"{stats.get('suns', 0)} of {stats.get('suns_present', 0)} suns, "
                       f"{stats.get('local_lights', 0)} of {stats.get('local_lights_present', 0)} spot/point/area")
        shaded, pairs = stats.get("local_light_pairs", [0, 0])
        if pairs:  # scene/light_reach.py: the lights in each object's list
            col.label(text=f"Spot/point lights shaded: {shaded} of {pairs} object-light pairs")
        col.label(text=f"Mesh arrays in memory: {stats.get('mesh_cpu_bytes', 0) / 2**20:.1f} MiB, "
                       f"hulls {stats.get('outline_hull_bytes', 0) / 2**20:.1f} MiB")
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
            state += ", soft" if shadow.get("soft") else ""  # the soft lookup compiled in for it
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


def panel_poll(panel, context) -> bool:
    """A panel class's own poll, True when it has none."""
    poll = getattr(panel, "poll", None)
    return poll is None or poll(context)


class PropertiesPanel:
    """The same settings in the Properties editor, where Blender users look for an engine's options:
    `mirrors` is the N-panel whose draw (and poll) it shows."""

    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_label = "Shader Demo"
    COMPAT_ENGINES = {ENGINE_ID}
    mirrors = None  # the N-panel class (set by each subclass)

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        cls.draw = cls.mirrors.draw

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES and panel_poll(cls.mirrors, context)


class RENDER_PT_shaderdemo(PropertiesPanel, bpy.types.Panel):
    bl_context = "render"
    mirrors = VIEW3D_PT_shaderdemo_scene


class OBJECT_PT_shaderdemo(PropertiesPanel, bpy.types.Panel):
    bl_context = "object"
    mirrors = VIEW3D_PT_shaderdemo_object


class DATA_PT_shaderdemo_light(PropertiesPanel, bpy.types.Panel):
    bl_context = "data"
    mirrors = VIEW3D_PT_shaderdemo_light


class PassesPanel:
    """View Layer Properties > Passes with this engine: the passes it writes, as EEVEE's panels show theirs
    (Blender's Light Groups panel is shown for it too: blender/engine.py)."""

    bl_space_type = "PROPERTIES"
    bl_region_type = "WINDOW"
    bl_context = "view_layer"
    bl_parent_id = "VIEWLAYER_PT_layer_passes"
    COMPAT_ENGINES = {ENGINE_ID}
    flags: tuple = ()  # (owner: "" the view layer, "shaderdemo" ours; property)

    @classmethod
    def poll(cls, context):
        return context.engine in cls.COMPAT_ENGINES

    def draw(self, context):
        layout = property_layout(self)
        view_layer = context.view_layer
        col = layout.column(heading="Include", align=True)
        for owner, name in self.flags:
            col.prop(getattr(view_layer, owner) if owner else view_layer, name)


class VIEWLAYER_PT_shaderdemo_passes_data(PassesPanel, bpy.types.Panel):
    bl_label = "Data"
    flags = (("", "use_pass_combined"), ("", "use_pass_z"), ("", "use_pass_mist"), ("", "use_pass_normal"),
             ("", "use_pass_position"), ("", "use_pass_object_index"), ("", "use_pass_material_index"))


class VIEWLAYER_PT_shaderdemo_passes_light(PassesPanel, bpy.types.Panel):
    bl_label = "Light"
    flags = (("", "use_pass_shadow"), ("", "use_pass_emit"), ("", "use_pass_environment"))


class VIEWLAYER_PT_shaderdemo_passes_ours(PassesPanel, bpy.types.Panel):
    bl_label = "Shader Demo"
    flags = (("shaderdemo", "use_pass_outline"), ("shaderdemo", "use_pass_cel_band"),
             ("shaderdemo", "use_pass_shadow_factors"), ("shaderdemo", "use_pass_pre_blur"))


# Each effect's settings: a sub-panel of its own under the owner's panel, in the N-panel and in the
# Properties editor, its on/off toggle in the header (as EEVEE's), drawn by the effect's `draw`.
PARENTS = {"Scene": (VIEW3D_PT_shaderdemo_scene, RENDER_PT_shaderdemo),
           "Object": (VIEW3D_PT_shaderdemo_object, OBJECT_PT_shaderdemo),
           "Light": (VIEW3D_PT_shaderdemo_light, DATA_PT_shaderdemo_light)}


def settings_owner(context, owner: str):
    """The ID whose .shaderdemo the owner's panels show: the scene, the active object, its light."""
    if owner == "Scene":
        return context.scene
    ob = context.active_object
    return ob if owner == "Object" else ob.data


def effect_panel(effect, owner: str, settings, parent) -> type:
    """A collapsible sub-panel of `parent` with the effect's settings on `owner`."""

    def group(context):
        return getattr(settings_owner(context, owner).shaderdemo, effect.name)

    def poll(cls, context):
        return panel_poll(parent, context) and (settings.poll is None
                                                or settings.poll(context, settings_owner(context, owner)))

    def draw_header(self, context):
        self.layout.prop(group(context), settings.toggle, text="")

    def draw(self, context):
        layout = property_layout(self)
        settings.draw_body(layout, group(context), context)

    space = "VIEW3D" if parent.bl_space_type == "VIEW_3D" else parent.__name__.split("_PT_")[0]
    namespace = {
        "bl_label": effect.label, "bl_parent_id": parent.__name__, "bl_space_type": parent.bl_space_type,
        "bl_region_type": parent.bl_region_type, "bl_options": {"DEFAULT_CLOSED"},
        "poll": classmethod(poll), "draw": draw,
        "shaderdemo_effect": effect.name, "shaderdemo_owner": owner,  # what it shows (tests, scripts)
    }
    for name in ("bl_category", "bl_context", "COMPAT_ENGINES"):
        if hasattr(parent, name):
            namespace[name] = getattr(parent, name)
    if settings.toggle is not None:
        namespace["draw_header"] = draw_header
    return type(f"{space}_PT_shaderdemo_{owner.lower()}_{effect.name}", (bpy.types.Panel,), namespace)


EFFECT_PANELS = tuple(effect_panel(effect, owner, settings, parent)
                      for owner, parents in PARENTS.items() for parent in parents
                      for effect in EFFECTS for o, settings in effect.settings.items() if o == owner)
CLASSES = (VIEW3D_PT_shaderdemo_scene, VIEW3D_PT_shaderdemo_object, VIEW3D_PT_shaderdemo_light,
           RENDER_PT_shaderdemo, OBJECT_PT_shaderdemo, DATA_PT_shaderdemo_light, *EFFECT_PANELS,
           VIEWLAYER_PT_shaderdemo_passes_data, VIEWLAYER_PT_shaderdemo_passes_light, VIEWLAYER_PT_shaderdemo_passes_ours,
           VIEW3D_PT_shaderdemo_stats, VIEW3D_PT_shaderdemo_shaders)  # sub-panels show in this order


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister() -> None:
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
