"""render_image: a script's render of a scene, through Blender's render pipeline as F12 (or, asked
for, as the viewport draws it), and the request the engine's next render answers."""

from __future__ import annotations

from dataclasses import dataclass

import bpy
import numpy as np

from . import ENGINE_ID, gpu_context
from ..draw.frame_graph import read_pixels
from ..render.renderer import get_renderer, validate_size
from ..scene.boundary import UserError
from ..scene.camera import camera_view_from_object


def scene_view_layer(scene):
    """The view layer a script means for `scene`: the context's for the active scene, else its first."""
    return bpy.context.view_layer if bpy.context.scene == scene else scene.view_layers[0]


def evaluated_depsgraph(scene):
    """The evaluated view-layer depsgraph of `scene`, which need not be the active scene."""
    context = bpy.context
    if context.scene == scene:
        return context.evaluated_depsgraph_get()
    with context.temp_override(scene=scene, view_layer=scene_view_layer(scene)):
        return context.evaluated_depsgraph_get()


def output_size(scene) -> tuple[int, int]:
    """Resolution x percentage, as Blender computes it."""
    render = scene.render
    return (render.resolution_x * render.resolution_percentage // 100,
            render.resolution_y * render.resolution_percentage // 100)


@dataclass
class RenderRequest:
    """What render_image asks of the engine's next render of `scene` (size, camera), and what
    the engine hands back (bottom-up pixels, or the error it met)."""

    scene: str
    layer: str  # the view layer asked for: Blender renders every layer, the others are skipped
    width: int
    height: int
    camera: object  # a camera object
    pixels: np.ndarray | None = None
    error: Exception | None = None


_request: RenderRequest | None = None


def pending_request(scene) -> bool:
    """A render_image request for `scene` waits (for a view layer other than the one rendering)."""
    return _request is not None and _request.scene == scene.original.name


def take_request(scene, layer: str) -> RenderRequest | None:
    """The pending render_image request for `scene` and its view layer `layer` (engine.render
    calls this once per view layer it is asked to render)."""
    global _request
    if not pending_request(scene) or _request.layer != layer:
        return None
    request, _request = _request, None
    return request


def render_image(scene, width: int | None = None, height: int | None = None, camera=None,
                 viewport: bool = False) -> np.ndarray:
    """Render `scene` through the scene camera (or `camera`) to an (H, W, 4) float32 linear image, row 0 at the top.

    The image is the F12 image: it goes through Blender's render pipeline (the render
    depsgraph: render visibility, render modifier levels), only at the size asked and
    without a border. `viewport=True` draws what the viewport would show through the camera
    instead (viewport visibility and modifier levels, the viewport's widget setting).
    """
    get_renderer()
    default_width, default_height = output_size(scene)
    width = default_width if width is None else width
    height = default_height if height is None else height
    camera = camera if camera is not None else scene.camera
    if camera is None:
        raise UserError(f"scene '{scene.name}' has no camera: set Scene > Camera or pass camera=")
    if camera.type != "CAMERA":
        raise UserError(f"object '{camera.name}' is a {camera.type.lower()}, not a camera")
    gpu_context.ensure()
    width, height = validate_size(width, height)
    if viewport:
        return _render_viewport_image(scene, width, height, camera)
    return _render_through_pipeline(scene, width, height, camera)


def _render_viewport_image(scene, width: int, height: int, camera) -> np.ndarray:
    renderer = get_renderer()
    depsgraph = evaluated_depsgraph(scene)
    view = camera_view_from_object(depsgraph, camera.evaluated_get(depsgraph), width, height)
    texture, _stats = renderer.render(depsgraph, view, "VIEWPORT")
    return np.ascontiguousarray(read_pixels(texture)[::-1])


def _render_through_pipeline(scene, width: int, height: int, camera) -> np.ndarray:
    global _request

    render = scene.render
    engine = render.engine
    view_layer = scene_view_layer(scene)
    request = RenderRequest(scene.name, view_layer.name, width, height, camera)
    _request = request
    try:
        if engine != ENGINE_ID:
            render.engine = ENGINE_ID
        # As the context scene: the operator's scene= argument alone renders (and moves the
        # scene to) the *active* scene's frame (measured on 5.0.1), and the context scene's
        # view-layer depsgraph is brought up to date first, which reports the scene's edits.
        with bpy.context.temp_override(scene=scene, view_layer=view_layer):
            bpy.ops.render.render(layer=view_layer.name)
    except RuntimeError:
        if request.error is None:
            raise
    finally:
        _request = None
        if render.engine != engine:
            render.engine = engine
    if request.error is not None:
        raise request.error
    if request.pixels is None:
        raise UserError(f"scene '{scene.name}' was not rendered (is its view layer '{view_layer.name}' "
                        f"excluded from rendering?)")
    return np.ascontiguousarray(request.pixels[::-1])
