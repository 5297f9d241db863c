"""Settings saved with the .blend (Scene, Object and Light .shaderdemo) and the add-on preferences."""

from __future__ import annotations

import os

import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, FloatVectorProperty, IntProperty, PointerProperty,
                       StringProperty)

from ..render.shader_reload import ADDON_ID
from ..scene.boundary import MIN_WAVELENGTH
from ..effects.inspector import STAGES


def tag_owner(self, _context) -> None:
    """Custom properties do not tag the depsgraph by themselves: do it, so evaluated copies
    (what the renderer reads, animation included) and the viewport see the change.

    No setting of ours changes Blender's geometry (tessellation, hulls and waves are ours and
    keyed by their settings), so an object is tagged as a transform update. Blender still
    reports a geometry update of the object and its mesh for the RNA set itself (measured on
    5.0.1); the mesh cache settles that by fingerprint, without re-extracting (mesh_cache.py)."""
    owner = self.id_data
    if isinstance(owner, bpy.types.Object):
        owner.update_tag(refresh={"OBJECT"})
    else:
        owner.update_tag()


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
    show_wireframe: BoolProperty(
        name="Wireframe", update=tag_owner, default=False, description="Draw the meshes' real edges over the shading")
    wireframe_color: FloatVectorProperty(
        name="Wire Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.0, 0.0, 0.0),
        description="Colour of the wireframe lines")
    wave_clock: EnumProperty(
        name="Wave Clock", update=tag_owner,
        items=(("SCENE", "Scene Time", "Waves follow the frame (frame / fps): they move during playback"),
               ("FREE", "Free Running", "Waves move in the viewport all the time; renders still use scene time")),
        default="SCENE", description="What time drives the waves in the viewport")
    use_blur: BoolProperty(
        name="Blur", update=tag_owner, default=False,
        description="Gaussian blur of the whole frame (downscale, horizontal, vertical, upscale, composite)")
    blur_downscale: EnumProperty(
        name="Downscale", update=tag_owner,
        items=(("1", "Full", "Blur at full resolution"),
               ("2", "1/2", "Blur at half resolution (the original)"),
               ("4", "1/4", "Blur at quarter resolution")),
        default="2", description="Resolution the blur passes run at; the result is upscaled bilinearly")
    blur_taps: EnumProperty(
        name="Taps", update=tag_owner,
        items=(("5", "5", "5-tap kernel"), ("9", "9", "9-tap kernel (the original)"),
               ("13", "13", "13-tap kernel"), ("25", "25", "25-tap kernel")),
        default="9", description="Kernel width of each separable pass, in blur-resolution texels")
    blur_sigma: FloatProperty(
        name="Sigma", update=tag_owner, default=3.0, min=0.0, soft_max=20.0,
        description="Standard deviation of the Gaussian, in full-resolution pixels")
    blur_linear_sampling: BoolProperty(
        name="Linear Sampling", update=tag_owner, default=False,
        description="Let one bilinear fetch take two taps: the same kernel with about half the fetches")
    blur_strength: FloatProperty(
        name="Mix", update=tag_owner, default=1.0, min=0.0, max=1.0, subtype="FACTOR",
        description="How much of the blurred frame is composited over the sharp one")
    triangle_budget: IntProperty(
        name="Triangle Budget", update=tag_owner, default=20_000_000, min=1000,
        description="Most triangles tessellation may produce for the scene; larger requests are scaled down")
    shadow_resolution: EnumProperty(
        name="Shadow Map", update=tag_owner,
        items=(("512", "512", ""), ("1024", "1024", ""), ("2048", "2048", ""), ("4096", "4096", "")),
        default="2048", description="Resolution of each light's shadow map; a sun's cascades share it (two: half "
                                    "each, three or four: a quarter each)")
    shadow_filter: EnumProperty(
        name="Filter", update=tag_owner,
        items=(("NONE", "None", "One comparison: hard, aliased edges (the original)"),
               ("PCF3", "PCF 3x3", "Percentage-closer filtering over 3x3 texels"),
               ("PCF5", "PCF 5x5", "Percentage-closer filtering over 5x5 texels: softer"),
               ("POISSON", "Poisson Disc", "12 comparisons on a Poisson disc")),
        default="PCF3", description="How shadow edges are filtered")
    shadow_cascade_count: IntProperty(
        name="Cascades", update=tag_owner, default=4, min=1, max=4,
        description="Shadow maps per sun, each covering a range of distances from the camera (nearer ones "
                    "finer), all fitted to what the camera sees and sharing the sun's shadow map")
    shadow_cascade_lambda: FloatProperty(
        name="Split Lambda", update=tag_owner, default=0.75, min=0.0, max=1.0, subtype="FACTOR",
        description="Where the cascades split: 0 evenly in distance, 1 logarithmically (more texels near the "
                    "camera); the practical split scheme mixes the two")
    shadow_cascade_blend: FloatProperty(
        name="Cascade Blend", update=tag_owner, default=0.1, min=0.0, max=0.5, subtype="FACTOR",
        description="Share of each cascade's range, at its far end, over which it fades into the next one "
                    "(0: a hard switch, and the bands' second lookup is not compiled in)")
    shadow_max_distance: FloatProperty(
        name="Max Distance", update=tag_owner, default=0.0, min=0.0, soft_max=1000.0, subtype="DISTANCE",
        description="Farthest a sun's shadows reach from the camera (0: the camera's clip end); surfaces beyond "
                    "are lit")
    shadow_bias_constant: FloatProperty(
        name="Constant Bias", update=tag_owner, default=1.0, min=0.0, soft_max=10.0,
        description="Depth bias in shadow-map texels (against acne on surfaces facing the light)")
    shadow_bias_slope: FloatProperty(
        name="Slope Bias", update=tag_owner, default=1.5, min=0.0, soft_max=10.0,
        description="Extra depth bias in texels per unit of tan(angle to the light) (against acne at grazing angles)")
    shadow_normal_offset: FloatProperty(
        name="Normal Offset", update=tag_owner, default=1.0, min=0.0, soft_max=10.0,
        description="Look shadows up this many texels off the surface along its normal, more at grazing angles")
    inspect_shadow_map: IntProperty(
        name="Map", update=tag_owner, default=1, min=1, max=4,
        description="Which shadow-casting light's map the Shadow Map stage shows (in the order of the stats)")
    inspect_stage: EnumProperty(
        name="Show", update=tag_owner, default="FINAL",
        items=[(stage, info.label, info.description) for stage, info in STAGES.items()],
        description="Show the final image or one intermediate target of the frame (pass inspector)")
    show_widgets: BoolProperty(
        name="Widgets", update=tag_owner, default=True,
        description="Draw light widgets in the viewport: spot aim with marks and cone rim, sun arrows")
    widgets_in_render: BoolProperty(
        name="Widgets in Render", update=tag_owner, default=False,
        description="Draw the light widgets in F12 and command-line renders too")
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
    cel_band_count: IntProperty(
        name="Bands", update=tag_owner, default=4, min=1, max=8,
        description="Number of cel bands (one more than the thresholds used)")
    cel_thresholds: FloatVectorProperty(
        name="Thresholds", update=tag_owner, size=7, min=0.0, max=1.0,
        default=(0.95, 0.5, 0.05, 0.0, 0.0, 0.0, 0.0),
        description="Light intensity a texel must exceed (>) for each band, from the top band down")
    cel_factors: FloatVectorProperty(
        name="Factors", update=tag_owner, size=8, min=0.0, soft_max=1.0,
        default=(1.0, 0.7, 0.35, 0.2, 0.2, 0.2, 0.2, 0.2),
        description="Brightness of each band, top band first; the last used one is below every threshold")
    cel_soft_edges: BoolProperty(
        name="Soft Edges", update=tag_owner, default=False,
        description="Blend band edges over about a pixel (screen-space derivative) to remove stair-steps")
    cast_shadows: BoolProperty(
        name="Cast Shadows", update=tag_owner, default=True, description="This object casts shadows")
    receive_shadows: BoolProperty(
        name="Receive Shadows", update=tag_owner, default=True, description="Shadows fall on this object")
    use_outline: BoolProperty(
        name="Outline", update=tag_owner, default=False, description="Draw a coloured outline around this object")
    outline_color: FloatVectorProperty(
        name="Color", update=tag_owner, subtype="COLOR", size=3, min=0.0, soft_max=1.0, default=(0.02, 0.02, 0.02),
        description="Colour of the outline")
    outline_width: FloatProperty(
        name="Width", update=tag_owner, default=0.03, min=0.0, soft_max=10.0,
        description="Outline width: world units or pixels, as Width Mode says")
    outline_width_mode: EnumProperty(
        name="Width Mode", update=tag_owner,
        items=(("WORLD", "World", "Width in world units: thinner with distance, like a shell"),
               ("PIXELS", "Pixels", "Width in screen pixels, the same at any distance")),
        default="WORLD", description="What the outline width is measured in")
    outline_mode: EnumProperty(
        name="Method", update=tag_owner,
        items=(("HULL", "Inverted Hull", "The original's hull: vertices pushed out along smoothed normals, "
                                         "front faces culled; one extra draw of the same buffers"),
               ("SCREEN", "Screen Space", "A post pass on depth and normal discontinuities of the frame; "
                                          "also outlines inner creases")),
        default="HULL", description="How the outline is made")
    use_tessellation: BoolProperty(
        name="Tessellation", update=tag_owner, default=False,
        description="Subdivide this object's triangles on the CPU before drawing (cached until it changes)")
    tess_edge_factor: FloatProperty(
        name="Edge Factor", update=tag_owner, default=4.0, min=1.0, max=64.0,
        description="Segments along each triangle edge (the original used a fixed 4); fractional allowed")
    tess_inside_factor: FloatProperty(
        name="Inside Factor", update=tag_owner, default=4.0, min=1.0, max=64.0,
        description="Density inside each triangle; equal to the edge factor gives a regular grid")
    tess_partitioning: EnumProperty(
        name="Partitioning", update=tag_owner,
        items=(("INTEGER", "Integer", "Round factors up to whole segments (the original)"),
               ("FRACTIONAL_ODD", "Fractional Odd", "Odd segment counts; new vertices grow in smoothly"),
               ("FRACTIONAL_EVEN", "Fractional Even", "Even segment counts; new vertices grow in smoothly"),
               ("POW2", "Power of 2", "Round factors up to a power of two")),
        default="INTEGER", description="How factors become segment counts (as Direct3D 11's tessellator)")
    tess_surface: EnumProperty(
        name="Surface", update=tag_owner,
        items=(("FLAT", "Flat", "New vertices on the flat triangle (the original)"),
               ("PHONG", "Phong", "Phong tessellation: vertices pulled onto the tangent planes of the corners"),
               ("PN", "PN Triangles", "Curved PN triangles (cubic Bezier patches from positions and normals)")),
        default="FLAT", description="Where the new vertices go: a low-poly sphere becomes round with Phong or PN")
    use_wave: BoolProperty(
        name="Wave", update=tag_owner, default=False,
        description="Displace this object along its local Z by a travelling sine wave (in the vertex shader)")
    wave_height: FloatProperty(
        name="Height", update=tag_owner, default=0.2, soft_min=-2.0, soft_max=2.0, subtype="DISTANCE",
        description="Amplitude of the wave, in object units")
    wave_length: FloatProperty(
        name="Wavelength", update=tag_owner, default=2.0, min=MIN_WAVELENGTH, soft_max=20.0, subtype="DISTANCE",
        description="Distance between two crests, in object units")
    wave_speed: FloatProperty(
        name="Speed", update=tag_owner, default=0.5, soft_min=-10.0, soft_max=10.0,
        description="Waves per second passing a point (negative reverses the direction)")
    wave_direction: EnumProperty(
        name="Direction", update=tag_owner,
        items=(("X", "Along X", "Crests parallel to local Y, travelling along X"),
               ("Y", "Along Y", "Crests parallel to local X, travelling along Y"),
               ("CROSSED", "Both Axes", "The average of the X and Y waves: a crossed pattern"),
               ("RADIAL", "Radial", "Rings around the object's origin")),
        default="X", description="Which way the wave runs, in object space")


class ShaderDemoLightSettings(bpy.types.PropertyGroup):
    falloff: EnumProperty(
        name="Fall-off", update=tag_owner,
        items=(("ORIGINAL", "Original", "1 - smoothstep(0, range, distance), the original's fall-off (no decay "
                                        "without a custom distance)", 0),
               ("INVERSE_SQUARE", "Inverse Square", "Physical 1/distance^2, ending smoothly at the custom distance",
                1),
               ("UNITS", "Light Units", "The scene's Light Units decide: Inverse Square in Blender units, Original "
                                        "in Original units", 2)),
        default="UNITS", description="How a spot or point light fades with distance")
    shadow_resolution: EnumProperty(
        name="Shadow Map", update=tag_owner,
        items=(("0", "Scene", "The scene's shadow-map resolution"), ("512", "512", ""), ("1024", "1024", ""),
               ("2048", "2048", ""), ("4096", "4096", "")),
        default="0", description="This light's shadow-map resolution")
    use_specular: BoolProperty(
        name="Specular", update=tag_owner, default=False, description="Add a Blinn-Phong highlight from this light")
    specular_strength: FloatProperty(
        name="Strength", update=tag_owner, default=0.5, min=0.0, soft_max=4.0,
        description="Brightness of the highlight")
    specular_hardness: FloatProperty(
        name="Hardness", update=tag_owner, default=32.0, min=1.0, soft_max=512.0,
        description="Blinn-Phong exponent: higher is a smaller, sharper highlight")


def _shader_folder_changed(_self, _context) -> None:
    from ..render import shader_reload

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
        from ..render.shader_reload import ENV_VAR

        layout = self.layout
        layout.prop(self, "shader_dir")
        if not self.shader_dir and os.environ.get(ENV_VAR):
            layout.label(text=f"Empty: {ENV_VAR} is used ({os.environ[ENV_VAR]})", icon="INFO")
        row = layout.row()
        row.operator("shaderdemo.copy_shaders", icon="DUPLICATE")
        row.operator("shaderdemo.reload_shaders", icon="FILE_REFRESH")


CLASSES = (ShaderDemoSceneSettings, ShaderDemoObjectSettings, ShaderDemoLightSettings, ShaderDemoPreferences)


def register() -> None:
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.shaderdemo = PointerProperty(type=ShaderDemoSceneSettings)
    bpy.types.Object.shaderdemo = PointerProperty(type=ShaderDemoObjectSettings)
    bpy.types.Light.shaderdemo = PointerProperty(type=ShaderDemoLightSettings)


def unregister() -> None:
    del bpy.types.Light.shaderdemo
    del bpy.types.Object.shaderdemo
    del bpy.types.Scene.shaderdemo
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
