"""Settings saved with the .blend and the add-on preferences.

`Scene.shaderdemo` holds the frame's own settings (light units, ambient, background, precision),
`Object.shaderdemo` the shading model; each effect's settings are a group of their own under its
name (`Scene.shaderdemo.blur.sigma`, `Object.shaderdemo.outline.width`), declared by the effect
(effects/<name>/settings.py) and added here from the registry. Files saved with the flat
settings of version 1 are migrated on load (versioning.py)."""

from __future__ import annotations

import os

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatVectorProperty, PointerProperty, StringProperty

from .shader_reload import ADDON_ID
from ..effects import EFFECTS
from ..effects.base import tag_owner


class ShaderDemoSceneSettings(bpy.types.PropertyGroup):
    light_units: EnumProperty(
        name="Light Units", update=tag_owner,
        items=(("BLENDER", "Blender", "As EEVEE and Cycles: a sun gives colour x strength / pi, spot and point lights "
                                      "fall off by the inverse square, the ambient is the World's colour, values "
                                      "stay HDR for the view transform", 0),
               ("ORIGINAL", "Original", "The demo program's: a sun gives colour x strength, spot and point lights the "
                                        "original fall-off, the Ambient colour below, clamped when Saturate is on", 1)),
        default="BLENDER", description="What light strengths, powers and the World mean (the demo scenes use Original)")
    ambient_color: FloatVectorProperty(
        name="Ambient", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.2, 0.2, 0.2),
        description="Original units: light every LIT surface receives even when no light faces it (the original's "
                    "0.2 grey); Blender units take the World's colour instead")
    saturate: BoolProperty(
        name="Saturate", update=tag_owner, default=True,
        description="Original units: clamp ambient + lights to [0, 1] as the original did; off keeps HDR values "
                    "(Blender units always keep them)")
    use_background_override: BoolProperty(
        name="Override Background", update=tag_owner, default=False,
        description="Use the colour below instead of the World's viewport colour")
    background_color: FloatVectorProperty(
        name="Background", update=tag_owner, subtype="COLOR", size=4, min=0.0, soft_max=1.0, default=(0.05, 0.05, 0.05, 1.0),
        description="Background colour when overriding the World")
    target_format: EnumProperty(
        name="Precision", update=tag_owner,
        items=(("RGBA32F", "Float 32", "32-bit float targets: exact read-back"),
               ("RGBA16F", "Float 16", "Half-float targets: half the memory and bandwidth")),
        default="RGBA32F", description="Format of the frame's colour targets")


class ShaderDemoObjectSettings(bpy.types.PropertyGroup):
    shading_model: EnumProperty(
        name="Shading", update=tag_owner,
        items=(("LIT", "Lit", "Base colour x (ambient + Lambert from the scene's lights)"),
               ("CEL", "Cel", "Toon shading: the Lambert light quantised into bands"),
               ("UNLIT", "Unlit", "Base colour only, no lighting")),
        default="LIT", description="How Shader Demo shades this object")


class ShaderDemoLightSettings(bpy.types.PropertyGroup):
    """Light.shaderdemo: only the effects' groups (below)."""


def _passes_changed(self, _context) -> None:
    """The Render Result's passes (and the Render Layers node's sockets) follow the settings."""
    for view_layer in self.id_data.view_layers:
        view_layer.update_render_passes()


class ShaderDemoViewLayerSettings(bpy.types.PropertyGroup):
    """ViewLayer.shaderdemo: the render passes of our own (scene/render_passes.py OURS), beside Blender's."""

    use_pass_outline: BoolProperty(
        name="Outline", update=_passes_changed, default=False,
        description="The outlines alone (hull and screen-space), colour and alpha premultiplied, as they are "
                    "drawn over the image")
    use_pass_cel_band: BoolProperty(
        name="Cel Band", update=_passes_changed, default=False,
        description="The cel band of each cel-shaded pixel: 1 the brightest band, 2 the next...; 0 where no cel "
                    "surface is")
    use_pass_shadow_factors: BoolProperty(
        name="Shadow Factors", update=_passes_changed, default=False,
        description="A Shadow_<light> pass per shadow-casting light: the fraction of its light that reaches each "
                    "surface (1 lit, 0 in its shadow)")
    use_pass_pre_blur: BoolProperty(
        name="Pre-Blur", update=_passes_changed, default=False,
        description="The image before the blur (when the blur is on)")


def _shader_folder_changed(_self, _context) -> None:
    from . import shader_reload

    shader_reload.tag_viewports()  # the next frame reads the new folder's files


class ShaderDemoPreferences(bpy.types.AddonPreferences):
    """Preferences > Add-ons > Shader Demo (only when it is enabled as an add-on or extension; scripts
    and `blender -b` can set SHADERDEMO_SHADER_DIR instead)."""

    bl_idname = ADDON_ID

    shader_dir: StringProperty(
        name="Shader Folder", subtype="DIR_PATH", update=_shader_folder_changed,
        description="A folder of .glsl files that override the add-on's by name, reloaded while Blender runs "
                    "(Copy Shaders for Editing fills it)")

    def draw(self, _context):
        from .shader_reload import ENV_VAR

        layout = self.layout
        layout.prop(self, "shader_dir")
        if not self.shader_dir and os.environ.get(ENV_VAR):
            layout.label(text=f"Empty: {ENV_VAR} is used ({os.environ[ENV_VAR]})", icon="INFO")
        row = layout.row()
        row.operator("shaderdemo.copy_shaders", icon="DUPLICATE")
        row.operator("shaderdemo.reload_shaders", icon="FILE_REFRESH")


OWNER_GROUPS = {"Scene": ShaderDemoSceneSettings, "Object": ShaderDemoObjectSettings, "Light": ShaderDemoLightSettings}
for _owner, _group in OWNER_GROUPS.items():  # <owner>.shaderdemo.<effect>: each effect's group
    for _effect in EFFECTS:
        _settings = _effect.settings.get(_owner)
        if _settings is None:
            continue
        _group.__annotations__[_effect.name] = PointerProperty(type=_settings.group)
EFFECT_GROUPS = tuple(settings.group for effect in EFFECTS for settings in effect.settings.values())
CLASSES = (*EFFECT_GROUPS, ShaderDemoSceneSettings, ShaderDemoObjectSettings, ShaderDemoLightSettings,
           ShaderDemoViewLayerSettings, ShaderDemoPreferences)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.shaderdemo = PointerProperty(type=ShaderDemoSceneSettings)
    bpy.types.Object.shaderdemo = PointerProperty(type=ShaderDemoObjectSettings)
    bpy.types.Light.shaderdemo = PointerProperty(type=ShaderDemoLightSettings)
    bpy.types.ViewLayer.shaderdemo = PointerProperty(type=ShaderDemoViewLayerSettings)


def unregister() -> None:
    del bpy.types.ViewLayer.shaderdemo
    del bpy.types.Light.shaderdemo
    del bpy.types.Object.shaderdemo
    del bpy.types.Scene.shaderdemo
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
