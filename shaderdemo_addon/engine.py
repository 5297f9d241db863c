"""The "Shader Demo" render engine: F12 / `blender -b -E SHADERDEMO` and Rendered viewport shading."""

from __future__ import annotations

import sys
import traceback

import bpy
import gpu
import numpy as np
from gpu_extras.presets import draw_texture_2d

from . import gpu_context
from .renderer import get_renderer
from .snapshot import CameraView, UserError, camera_view_from_object


class ShaderDemoRenderEngine(bpy.types.RenderEngine):
    bl_idname = "SHADERDEMO"
    bl_label = "Shader Demo"
    bl_use_gpu_context = True
    bl_use_preview = False
    bl_use_shading_nodes_custom = False

    def render(self, depsgraph):
        if gpu_context.bootstrapping:
            return
        gpu_context.mark_ready()
        scene = depsgraph.scene
        width, height = self.resolution_x, self.resolution_y
        camera = self.camera_override or scene.camera
        try:
            if camera is None:
                raise UserError("no camera: set Scene > Camera")
            view = camera_view_from_object(depsgraph, camera.evaluated_get(depsgraph), width, height)
            renderer = get_renderer()
            texture, stats = renderer.render(depsgraph, view, "RENDER")
            pixels = renderer.read_pixels(texture)  # bottom-up, as the Render Result wants
        except UserError as error:
            self.report({"ERROR"}, f"Shader Demo: {error}")
            return
        except Exception as error:  # never a bare traceback in the user's face
            traceback.print_exc(file=sys.stderr)
            self.report({"ERROR"}, f"Shader Demo failed: {error} (details on the console)")
            return
        for message in _stats_messages(stats):
            self.report({"WARNING"}, message)
        result = self.begin_result(0, 0, width, height)
        result.layers[0].passes["Combined"].rect.foreach_set(pixels.ravel())
        self.end_result(result)

    def view_update(self, context, depsgraph):
        pass  # handlers.py tracks geometry changes; Blender redraws the viewport itself

    def view_draw(self, context, depsgraph):
        region = context.region
        camera = viewport_camera(region, context.region_data)
        try:
            texture, _stats = get_renderer().render(depsgraph, camera, "VIEWPORT")
        except UserError as error:
            self.report({"ERROR"}, f"Shader Demo: {error}")
            return
        except Exception as error:  # a redraw must not spam tracebacks: say it once per message
            message = f"Shader Demo failed: {error} (details on the console)"
            if message not in _reported_viewport_errors:
                _reported_viewport_errors.add(message)
                traceback.print_exc(file=sys.stderr)
            self.report({"ERROR"}, message)
            return
        gpu.state.blend_set("ALPHA_PREMULT")
        self.bind_display_space_shader(depsgraph.scene)
        draw_texture_2d(texture, (0, 0), region.width, region.height)
        self.unbind_display_space_shader()
        gpu.state.blend_set("NONE")


_reported_viewport_errors: set[str] = set()


def viewport_camera(region, region_3d) -> CameraView:
    """The viewport's own view and projection (camera view included: window_matrix has it)."""
    view = np.array(region_3d.view_matrix, dtype=np.float64)
    return CameraView(view=view, projection=np.array(region_3d.window_matrix, dtype=np.float64),
                      position=np.linalg.inv(view)[:3, 3], width=region.width, height=region.height)


def _stats_messages(stats: dict) -> list[str]:
    messages = list(stats.get("warnings", []))
    if stats.get("skipped"):
        details = "; ".join(f"{s['object']}: {s['reason']}" for s in stats["skipped"][:5])
        messages.append(f"Shader Demo: {len(stats['skipped'])} object note(s) - {details}")
    return messages


# Blender's own panels that make sense with this engine (light, camera, output, material colour...).
_EXTRA_PANELS = ("EEVEE_MATERIAL_PT_context_material", "EEVEE_MATERIAL_PT_surface",
                 "EEVEE_MATERIAL_PT_viewport_settings", "MATERIAL_PT_viewport", "WORLD_PT_viewport_display",
                 "EEVEE_WORLD_PT_surface")


def compatible_panels() -> list:
    """Panels that list BLENDER_RENDER (the custom-engine convention) plus a few material/world ones."""
    panels = []
    for panel in bpy.types.Panel.__subclasses__():
        engines = getattr(panel, "COMPAT_ENGINES", None)
        if engines is None:
            continue
        if "BLENDER_RENDER" in engines or panel.__name__ in _EXTRA_PANELS:
            panels.append(panel)
    return panels


def register() -> None:
    bpy.utils.register_class(ShaderDemoRenderEngine)
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.add(ShaderDemoRenderEngine.bl_idname)


def unregister() -> None:
    for panel in compatible_panels():
        panel.COMPAT_ENGINES.discard(ShaderDemoRenderEngine.bl_idname)
    bpy.utils.unregister_class(ShaderDemoRenderEngine)
