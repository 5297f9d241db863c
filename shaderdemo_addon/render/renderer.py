"""The one render path: snapshot -> frame graph -> passes -> target texture.

F12 and `blender -b` (engine.render), the viewport (engine.view_draw) and scripts
(`render_image`) all call `Renderer.render`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import bpy
import gpu
import numpy as np

from .. import effects
from ..blender import gpu_context
from . import shader_reload
from ..effects import shadows, wave
from .frame_data import MAX_LOCAL_LIGHTS, MAX_SHADOWS, MAX_SUNS, pack_frame_data, pack_object_data, uniform_buffer
from .frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, FrameGraph, TargetSpec, TexturePool, clear_texture
from ..scene.mesh_cache import MeshCache
from .shaders import ShaderCache
from ..scene.snapshot import CameraView, SceneSnapshot, UserError, build_snapshot, camera_view_from_object

def frame_targets(color_format: str) -> dict[str, TargetSpec]:
    """The scene's targets; effects declare theirs. Only targets a kept pass touches get allocated."""
    return {SCENE_COLOR: TargetSpec(color_format), SCENE_DEPTH: TargetSpec("DEPTH_COMPONENT32F"),
            "scene_normal": TargetSpec("RGBA16F"), "scene_light": TargetSpec("RGBA16F"),
            "scene_cascade": TargetSpec("RGBA16F")}


def validate_size(width, height) -> tuple[int, int]:
    limit = gpu.capabilities.max_texture_size_get()
    for label, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
            raise UserError(f"render {label} must be a whole number of pixels, got {value!r}")
        if value <= 0:
            raise UserError(f"render {label} must be at least 1 pixel, got {value}")
        if value > limit:
            raise UserError(f"render {label} {value} exceeds this GPU's texture limit of {limit} pixels")
    return int(width), int(height)


class Renderer:
    """Holds what lives across frames: compiled shaders, cached meshes, pooled targets, stats."""

    def __init__(self) -> None:
        self.shaders = ShaderCache()
        for effect in effects.EFFECTS:
            for name, builder in effect.SHADERS.items():
                self.shaders.declare(name, builder)
        self.meshes = MeshCache()
        self.shadow_cache = shadows.ShadowCache()
        self.pool = TexturePool()
        self.last_stats: dict = {}
        self._white_texture = None
        self._fullscreen_batch = None
        self._no_shadow = None

    def render(self, depsgraph, camera: CameraView, purpose: str, interactive: bool = False):
        """Draw one frame; returns (colour texture, stats). Raises UserError for bad input.

        purpose 'RENDER' or 'VIEWPORT' picks visibility and widget settings; `interactive` is
        a viewport redraw, whose waves may follow the free-running clock (and keep it ticking)."""
        start = time.perf_counter()
        width, height = validate_size(camera.width, camera.height)
        shader_reload.begin_frame(self.shaders, interactive)  # changed GLSL files: their shaders rebuild
        self.meshes.begin_frame()
        self.shadow_cache.begin_frame()
        snapshot = build_snapshot(depsgraph, camera, self.meshes, purpose, interactive)
        self.meshes.end_frame(_live_object_uids)
        snapshot.shadow_maps = shadows.plan(snapshot, self.shadow_cache)
        self.shadow_cache.end_frame()

        ctx = FrameContext(snapshot=snapshot, shaders=self.shaders, meshes=self.meshes, width=width, height=height)
        ctx.resources = self._frame_resources(snapshot)
        graph = FrameGraph(frame_targets(snapshot.settings.target_format), output=SCENE_COLOR)
        for effect in effects.EFFECTS:
            for render_pass in effect.passes(snapshot, graph):
                graph.add(render_pass)
        previous_viewport = gpu.state.viewport_get()
        try:
            gpu_context.resync_shader_bindings()  # before the first draw (shaders freed in another context)
            stats = graph.execute(ctx, self.pool, snapshot.settings.background)
        finally:
            gpu.state.viewport_set(*previous_viewport)
        texture = ctx.textures[graph.output]
        self.pool.end_frame()
        if interactive:
            wave.request_free_clock(snapshot.settings.wave_clock == "FREE" and any(o.waves for o in snapshot.objects))
        stats.update(
            size=[width, height],
            purpose=purpose,
            **self.shaders.frame_stats(),  # shaders_compiled, shaders_reloaded, shader_files_changed, ...
            extracted=list(self.meshes.extracted_this_frame),
            tessellated=list(self.meshes.tessellated_this_frame),
            uploaded=list(self.meshes.uploaded_this_frame),
            verified=list(self.meshes.verified_this_frame),
            freed=self.meshes.freed_this_frame + self.shadow_cache.freed_this_frame,
            cached={"meshes": len(self.meshes), "shadow_maps": len(self.shadow_cache)},
            objects=len(snapshot.objects),
            suns=len(snapshot.suns),
            local_lights=len(snapshot.local_lights),
            waves=sum(o.waves for o in snapshot.objects),
            shadow_maps=[m.describe() for m in snapshot.shadow_maps],
            stages=list(snapshot.stages),
            skipped=snapshot.skipped,
            warnings=snapshot.warnings + self.shaders.frame_warnings(),
            invalid_values=list(snapshot.report.issues),  # what the boundary replaced (also in warnings)
            total_ms=(time.perf_counter() - start) * 1000.0,
        )
        self.last_stats = stats
        return texture, stats

    def _frame_resources(self, snapshot: SceneSnapshot) -> dict:
        """Uniform buffers and textures the passes of this frame share."""
        settings = snapshot.settings
        if len(snapshot.suns) > MAX_SUNS:
            snapshot.warnings.append(f"{len(snapshot.suns)} sun lights: only the first {MAX_SUNS} are used")
        if len(snapshot.local_lights) > MAX_LOCAL_LIGHTS:
            snapshot.warnings.append(f"{len(snapshot.local_lights)} spot/point lights: only the first "
                                     f"{MAX_LOCAL_LIGHTS} are used")
        frame_raw = pack_frame_data(snapshot.camera, settings.ambient, snapshot.suns, snapshot.local_lights,
                                    settings.saturate, snapshot.shadow_maps)
        images = {}
        for ob in snapshot.objects:
            for look in ob.materials:
                if look.image is not None and look.image.name not in images:
                    images[look.image.name] = self._image_texture(look.image, snapshot)
        return {
            "frame_ubo": uniform_buffer(frame_raw),
            "object_ubos": [uniform_buffer(pack_object_data(o.model, o.normal_matrix, o.wave))
                            for o in snapshot.objects],
            "image_textures": {name: tex for name, tex in images.items() if tex is not None},
            "white_texture": self.white_texture(),
            "fullscreen_batch": self.fullscreen_batch(),
            "shadow_textures": self.shadow_textures(snapshot.shadow_maps),
        }

    @staticmethod
    def _image_texture(image, snapshot: SceneSnapshot):
        if not image.has_data and image.source == "FILE":
            try:
                image.reload()
            except RuntimeError:
                pass
        if image.size[0] == 0 or image.size[1] == 0:
            snapshot.warnings.append(f"image '{image.name}' could not be loaded; its base colour is used alone")
            return None
        return gpu.texture.from_image(image)

    def white_texture(self):
        if self._white_texture is None:
            self._white_texture = gpu.types.GPUTexture(
                (1, 1), format="RGBA8", data=gpu.types.Buffer("FLOAT", 4, [1.0, 1.0, 1.0, 1.0]))
        return self._white_texture

    def shadow_textures(self, maps) -> list:
        """The four shadow-map sampler slots: this frame's maps, a 1x1 depth texture elsewhere."""
        if self._no_shadow is None:
            self._no_shadow = gpu.types.GPUTexture((1, 1), format="DEPTH_COMPONENT32F")
            clear_texture(self._no_shadow)
        slots = [self._no_shadow] * MAX_SHADOWS
        for shadow in maps:
            slots[shadow.slot] = shadow.texture
        return slots

    def fullscreen_batch(self):
        """One triangle covering the target, for full-screen passes (any shader with a vec2 `pos`)."""
        if self._fullscreen_batch is None:
            fmt = gpu.types.GPUVertFormat()
            fmt.attr_add(id="pos", comp_type="F32", len=2, fetch_mode="FLOAT")
            vbo = gpu.types.GPUVertBuf(fmt, 3)
            vbo.attr_fill("pos", ((-1.0, -1.0), (3.0, -1.0), (-1.0, 3.0)))
            self._fullscreen_batch = gpu.types.GPUBatch(type="TRIS", buf=vbo)
        return self._fullscreen_batch

    @staticmethod
    def read_pixels(texture) -> np.ndarray:
        """(H, W, 4) float32 of a colour target, rows bottom-up as the GPU stores them."""
        width, height = texture.width, texture.height
        buffer = gpu.types.Buffer("FLOAT", width * height * 4)
        fb = gpu.types.GPUFrameBuffer(color_slots=(texture,))
        with fb.bind():
            fb.read_color(0, 0, width, height, 4, 0, "FLOAT", data=buffer)
        return np.frombuffer(buffer, dtype=np.float32).reshape(height, width, 4).copy()

    def forget_scene_data(self) -> None:
        """Drop everything derived from the scene (undo and file loads replace the data)."""
        self.meshes.clear()
        self.shadow_cache.clear()

    def free(self) -> None:
        self.shaders.clear()
        self.forget_scene_data()
        self.pool.clear()
        self._white_texture = None
        self._fullscreen_batch = None
        self._no_shadow = None
        self.last_stats = {}


def _live_object_uids() -> set[int]:
    return {ob.session_uid for ob in bpy.data.objects}


_renderer: Renderer | None = None


def get_renderer() -> Renderer:
    if _renderer is None:
        raise RuntimeError("Shader Demo is not registered: call shaderdemo_addon.register() first")
    return _renderer


def start() -> None:
    global _renderer
    _renderer = Renderer()


def stop() -> None:
    global _renderer
    wave.stop_free_clock()
    if _renderer is not None:
        _renderer.free()
    _renderer = None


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
    width: int
    height: int
    camera: object  # a camera object
    pixels: np.ndarray | None = None
    error: Exception | None = None


_request: RenderRequest | None = None


def take_request(scene) -> RenderRequest | None:
    """The pending render_image request for `scene` (engine.render calls this once per render)."""
    global _request
    if _request is None or _request.scene != scene.original.name:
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
    return np.ascontiguousarray(renderer.read_pixels(texture)[::-1])


def _render_through_pipeline(scene, width: int, height: int, camera) -> np.ndarray:
    global _request
    from ..blender.engine import ShaderDemoRenderEngine

    render = scene.render
    engine = render.engine
    view_layer = scene_view_layer(scene)
    request = RenderRequest(scene.name, width, height, camera)
    _request = request
    try:
        if engine != ShaderDemoRenderEngine.bl_idname:
            render.engine = ShaderDemoRenderEngine.bl_idname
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


def last_frame_stats() -> dict:
    """Statistics of the last frame drawn by any caller (see README: Python API; docs/manual.md for every key)."""
    return dict(_renderer.last_stats) if _renderer is not None else {}
