"""The "Shader Demo" render engine: F12 / `blender -b -E SHADERDEMO` and Rendered viewport shading."""

from __future__ import annotations

import sys
import traceback

import bpy
import gpu
import numpy as np
from gpu_extras.presets import draw_texture_2d

from . import ENGINE_ID, gpu_context
from .render_api import pending_request, take_request
from ..draw.frame_graph import read_pixels
from ..render.renderer import get_renderer
from ..scene.boundary import Report, UserError
from ..scene.camera import CameraView, camera_view_from_object, check_view, lens_of
from ..scene.motion import MotionSource
from ..scene.render_passes import SHADOW_FACTOR_PREFIX, registered_passes


class ShaderDemoRenderEngine(bpy.types.RenderEngine):
    bl_idname = ENGINE_ID
    bl_label = "Shader Demo"
    bl_use_gpu_context = True
    bl_use_preview = False
    bl_use_shading_nodes_custom = False

    def render(self, depsgraph):
        """F12, `blender -b -f/-a` and render_image (which asks for its own size and camera).

        Blender calls this once per view layer to render (`view_layer.use` on), with that layer's
        depsgraph (measured on 4.2.23 and 5.0.1; the operator's `layer=` does not narrow it in a
        script): each layer is drawn with its own visibility into its own layer of the Render
        Result, and each view of a multiview render with its own camera (render_view)."""
        if gpu_context.bootstrapping:
            return
        gpu_context.mark_ready()
        scene = depsgraph.scene
        view_layer = depsgraph.view_layer
        request = take_request(scene, view_layer.name)
        if request is None and (pending_request(scene) or not _renders_layer(scene, view_layer)):
            return  # render_image wants another layer, or Single Layer: this one stays empty
        for view in render_views(scene.render):
            try:
                pixels = self.render_view(depsgraph, request, view)
                passes = [(output, read_pixels(texture)) for output, texture in get_renderer().frame_passes]
            except Exception as error:  # never a bare traceback in the user's face
                if request is not None:
                    request.error = error  # render_image raises it
                if isinstance(error, UserError):
                    self.report({"ERROR"}, f"Shader Demo: {error}")
                else:
                    traceback.print_exc(file=sys.stderr)
                    self.report({"ERROR"}, f"Shader Demo failed: {error} (details on the console)")
                return
            if request is not None:
                if request.pixels is None:
                    request.pixels = pixels  # render_image returns the first view
                if (request.width, request.height) != (self.resolution_x, self.resolution_y) or scene.render.use_border:
                    return  # not the scene's frame: the Render Result stays empty
            self._write_result(scene.render, pixels, view_layer.name, view, passes)

    def update_render_passes(self, scene=None, renderlayer=None):
        """The passes the Render Result of a view layer holds (what the Render Layers node offers and
        the multilayer EXR writes): Blender calls this when a pass setting changes and before a render."""
        for format in registered_passes(renderlayer, scene):
            self.register_pass(scene, renderlayer, format.name, len(format.channels), format.channels, format.kind)

    def render_view(self, depsgraph, request, view: str) -> np.ndarray:
        """One image: one view ('' when not multiview) of one view layer, bottom-up as the Render
        Result wants (warnings reported)."""
        scene = depsgraph.scene
        if request is not None:
            width, height, camera = request.width, request.height, request.camera
        else:
            width, height = self.resolution_x, self.resolution_y
            camera = self.camera_override or scene.camera
        if camera is None:
            raise UserError("no camera: set Scene > Camera")
        camera_eval = camera.evaluated_get(depsgraph)
        if view:
            self.active_view_set(view)  # the view's camera: its model matrix and stereo shift
            world = np.array(self.camera_model_matrix(camera_eval), dtype=np.float64)
            shift_x = self.camera_shift_x(camera_eval)
            view_camera = camera_view_from_object(depsgraph, camera_eval, width, height, world, shift_x)

            def camera_world():
                return self.camera_model_matrix(camera.evaluated_get(depsgraph))
        else:
            view_camera = camera_view_from_object(depsgraph, camera_eval, width, height)

            def camera_world():
                return camera.evaluated_get(depsgraph).matrix_world
        renderer = get_renderer()
        motion = MotionSource(self.frame_set, camera_world, camera)  # motion blur: the scene at other times
        texture, stats = renderer.render(depsgraph, view_camera, "RENDER", between_samples=self._between_samples,
                                         motion_source=motion)
        for message in _stats_messages(stats):
            self.report({"WARNING"}, message)
        return read_pixels(texture)

    def _between_samples(self, done: int, total: int) -> bool:
        """F12's progress (the render window's header and bar); True when the user pressed Esc."""
        self.update_stats("", f"Shader Demo: sample {done} / {total}")
        self.update_progress(done / total)
        return cancel_requested(self)

    def _write_result(self, render_settings, pixels: np.ndarray, layer: str, view: str, passes=()) -> None:
        """Write the frame, or with a border its part inside the border, to the Render Result's
        `layer` and `view`: Combined and each render pass made (`passes`: (PassOutput, pixels)); a
        registered Shadow_<light> whose light has no shadow map this frame is 1, unshadowed. The
        result is always ended: one left open makes Blender's next render crash."""
        x0, y0, x1, y1 = border_pixels(render_settings, pixels.shape[1], pixels.shape[0])
        result = self.begin_result(0, 0, x1 - x0, y1 - y0, layer=layer, view=view)  # relative to the border
        try:
            result_passes = result.layers[0].passes
            _set_pass(result_passes["Combined"], pixels[y0:y1, x0:x1])
            made = set()
            for output, values in passes:
                target = result_passes.get(output.name)
                if target is not None:
                    _set_pass(target, values[y0:y1, x0:x1, list(output.components)])
                    made.add(output.name)
            for target in result_passes:
                if target.name.startswith(SHADOW_FACTOR_PREFIX) and target.name not in made:
                    target.rect.foreach_set(np.ones(len(target.rect) * target.channels, np.float32))
        except UserError as error:
            self.report({"ERROR"}, f"Shader Demo: {error}")
        finally:
            self.end_result(result)

    def view_update(self, context, depsgraph):
        pass  # handlers.py tracks geometry changes; Blender redraws the viewport itself

    def view_draw(self, context, depsgraph):
        region = context.region
        try:
            camera = viewport_camera(region, context.region_data, viewport_lens(context, depsgraph))
            texture, stats = get_renderer().render(depsgraph, camera, "VIEWPORT", interactive=True,
                                                   view_id=id(self))  # one engine per viewport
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
        if stats["samples"] < stats["samples_target"]:
            self.tag_redraw()  # one more sample next redraw, until the count is reached


_reported_viewport_errors: set[str] = set()


def _set_pass(render_pass, region: np.ndarray) -> None:
    """A Render Result pass's pixels from (rows, columns, its channels) floats, bottom-up."""
    rect = render_pass.rect
    if len(rect) != region.shape[0] * region.shape[1] or render_pass.channels != region.shape[2]:
        raise UserError(f"the Render Result's {render_pass.name} holds {len(rect)} pixels of {render_pass.channels} "
                        f"channels where the frame has {region.shape[0] * region.shape[1]} of {region.shape[2]}")
    rect.foreach_set(np.ascontiguousarray(region, dtype=np.float32).ravel())


def cancel_requested(engine) -> bool:
    """Whether the user cancelled the render (Esc): asked between samples, which then stop."""
    return bool(engine.test_break())


def border_pixels(render_settings, width: int, height: int) -> tuple[int, int, int, int]:
    """(x0, y0, x1, y1) of the part of a width x height frame that Blender renders, bottom-up:
    the whole frame, or with use_border the border as Blender computes it, in float32 and
    rounded down (in float64, 0.9 x 60 rounds down to 53 where Blender has 54)."""
    if not render_settings.use_border:
        return 0, 0, width, height
    f = np.float32
    x0, x1 = (int(f(v) * f(width)) for v in (render_settings.border_min_x, render_settings.border_max_x))
    y0, y1 = (int(f(v) * f(height)) for v in (render_settings.border_min_y, render_settings.border_max_y))
    if x1 <= x0 or y1 <= y0:
        return 0, 0, width, height  # Blender renders the whole frame for an empty border
    return x0, y0, x1, y1


def render_views(render_settings) -> list[str]:
    """The views one render draws: [''] without multiview, 'left' and 'right' for Stereo 3D, else
    each view whose `use` is on (Blender calls render once per layer, not per view)."""
    if not render_settings.use_multiview:
        return [""]
    if render_settings.views_format == "STEREO_3D":
        return ["left", "right"]
    return [v.name for v in render_settings.views if v.use] or [""]


def _renders_layer(scene, view_layer) -> bool:
    """Render > Single Layer (`use_single_layer`): only the window's view layer is drawn. Blender's
    F12 in a window skips the others itself; a script's render (bpy.ops.render.render) calls every
    layer, so the context's view layer decides here."""
    if not scene.render.use_single_layer:
        return True
    try:
        active = bpy.context.view_layer
    except (AttributeError, RuntimeError):  # no context in this thread: Blender's F12 chose the layers
        return True
    return active is None or active.name == view_layer.name


def viewport_camera(region, region_3d, lens=None) -> CameraView:
    """The viewport's own view and projection (camera view included: window_matrix has it); `lens`:
    the camera's depth of field when looking through it (viewport_lens)."""
    view = np.array(region_3d.view_matrix, dtype=np.float64)
    projection = np.array(region_3d.window_matrix, dtype=np.float64)
    check_view(view, projection, "the viewport's view")  # e.g. looking through a camera with a NaN lens
    return CameraView(view=view, projection=projection, position=np.linalg.inv(view)[:3, 3], width=region.width,
                      height=region.height, lens=lens)


def viewport_lens(context, depsgraph):
    """The depth of field a viewport shows: the camera's when the view looks through it (camera view,
    as Cycles' viewport), else none. No motion blur: the viewport evaluates no other time."""
    region_3d = context.region_data
    if getattr(region_3d, "view_perspective", None) != "CAMERA":
        return None
    space = getattr(context, "space_data", None)
    camera = space.camera if space is not None and getattr(space, "use_local_camera", False) else context.scene.camera
    if camera is None or camera.type != "CAMERA":
        return None
    view = np.array(region_3d.view_matrix, dtype=np.float64)
    if not np.isfinite(view).all() or abs(np.linalg.det(view)) < 1e-300:
        return None  # viewport_camera says why
    return lens_of(camera.evaluated_get(depsgraph), depsgraph, np.linalg.inv(view), Report())


def _stats_messages(stats: dict) -> list[str]:
    messages = list(stats.get("warnings", []))
    if stats.get("skipped"):
        details = "; ".join(f"{s['object']}: {s['reason']}" for s in stats["skipped"][:5])
        messages.append(f"Shader Demo: {len(stats['skipped'])} object note(s) - {details}")
    return messages


# Blender's own panels that make sense with this engine (light, camera, output, material colour...).
_EXTRA_PANELS = ("EEVEE_MATERIAL_PT_context_material", "EEVEE_MATERIAL_PT_surface",
                 "EEVEE_MATERIAL_PT_viewport_settings", "MATERIAL_PT_viewport", "WORLD_PT_viewport_display",
                 "EEVEE_WORLD_PT_surface", "VIEWLAYER_PT_layer_passes", "VIEWLAYER_PT_layer_passes_lightgroups",
                 "EEVEE_WORLD_PT_mist")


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
