"""The one render path: snapshot -> frame graph -> passes -> target texture.

F12 and `blender -b` (blender/engine.py: render), the viewport (view_draw) and scripts
(blender/render_api.py: render_image) all call `Renderer.render`.
"""

from __future__ import annotations

import time

import bpy
import gpu
import numpy as np

from .. import effects
from ..core.memory import release_freed_memory
from ..draw.composition import composition
from ..draw.frame_data import (MAX_LOCAL_LIGHTS, MAX_SHADOWS, MAX_SUNS, object_effect_blocks, object_uniform_buffers,
                               pack_frame_data, uniform_buffer)
from . import sampling
from .frame_plan import FramePlan
from .sample_cameras import frame_samples, frame_stats as camera_effect_stats
from ..draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, FrameGraph, FrameResources, TargetSpec, TexturePool, clear_texture
from ..scene.material_nodes import MISSING_IMAGE
from ..scene import area_lights
from ..scene.light_reach import light_list
from ..scene.mesh_cache import MeshCache
from ..draw.shader_bindings import resync_shader_bindings
from ..draw.shaders import ShaderCache
from ..scene.boundary import UserError
from ..scene.camera import CameraView
from ..scene.snapshot import SceneSnapshot, all_objects, build_snapshot

MAX_VIEWPORTS = 4  # viewports whose accumulated samples are kept (the least recently drawn goes first)


def frame_targets(color_format: str) -> dict[str, TargetSpec]:
    """The scene's targets and every effect's TARGETS. Only targets a kept pass touches get allocated."""
    targets = {SCENE_COLOR: TargetSpec(color_format, background=True), SCENE_DEPTH: TargetSpec("DEPTH_COMPONENT32F")}
    for effect in effects.EFFECTS:
        targets.update(effect.targets)
    return targets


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

    def __init__(self, begin_frame=None) -> None:
        """`begin_frame(shaders, interactive)` runs first in every frame (blender/shader_reload.py:
        the live-editing file check, which belongs to Blender's side: preferences, timers)."""
        self.begin_frame = begin_frame
        self.shaders = ShaderCache()
        for effect in effects.EFFECTS:
            for name, builder in effect.shaders.items():
                self.shaders.declare(name, builder)
        self.meshes = MeshCache()
        self.effect_caches = {e.name: e.hook("Cache")() for e in effects.EFFECTS if e.hook("Cache") is not None}
        self.pool = TexturePool()
        self.last_stats: dict = {}
        self.frame_passes: list = []  # the last frame's render passes: (PassOutput, texture holding it)
        self.viewport_samples: dict = {}  # viewport id -> the Accumulation of its samples so far
        self.scene_updates = 0  # depsgraph updates seen (blender/handlers.py): a viewport sum restarts
        self._texels: dict = {}  # one-texel textures: white (no image), magenta (a missing image)
        self._fullscreen_batch = None
        self._no_shadow = None

    def render(self, depsgraph, camera: CameraView, purpose: str, interactive: bool = False, between_samples=None,
               view_id: int = 0, motion_source=None):
        """Draw one frame; returns (colour texture, stats). Raises UserError for bad input.

        purpose 'RENDER' or 'VIEWPORT' picks visibility and widget settings; `interactive` is
        a viewport redraw, whose waves may follow the free-running clock (and keep it ticking), and
        which adds one sample to the viewport's accumulation (render/sampling.py); between_samples(done,
        total) is told the progress and asked whether to stop (F12's Esc); `view_id` tells viewports apart (each
        accumulates its own samples); `motion_source` (scene/motion.py MotionSource: F12's frame_set) lets
        a render with Motion Blur walk the scene at the shutter's times."""
        start = time.perf_counter()
        width, height = validate_size(camera.width, camera.height)
        if self.begin_frame is not None:
            self.begin_frame(self.shaders, interactive)  # changed GLSL files: their shaders rebuild
        self.meshes.begin_frame()
        for cache in self.effect_caches.values():
            cache.begin_frame()
        snapshot = build_snapshot(depsgraph, camera, self.meshes, purpose, effects.EFFECTS, interactive, motion_source)
        self.meshes.end_frame(_live_object_uids)
        plan = FramePlan(render_passes=set(snapshot.values.passes.names))  # beside the snapshot, not changed from here on
        samples = frame_samples(snapshot, self._sample_count(snapshot), plan.warnings)
        plan.changing, plan.samples = samples.changing, samples.total
        for effect in effects.EFFECTS:
            plan_hook = effect.hook("plan")
            if plan_hook is not None:
                plan_hook(snapshot, plan, self.effect_caches.get(effect.name))
        for cache in self.effect_caches.values():
            cache.end_frame()

        ctx = FrameContext(snapshot=snapshot, shaders=self.shaders, meshes=self.meshes, width=width, height=height,
                           resources=self._frame_resources(snapshot, plan))
        graph = FrameGraph(frame_targets(snapshot.values.target_format))
        for effect in effects.EFFECTS:
            color = graph.color_input()
            for render_pass in effect.passes(snapshot, plan, graph):
                graph.add(render_pass, color)
        previous_viewport = gpu.state.viewport_get()
        try:
            resync_shader_bindings()  # before the first draw (shaders freed in another context)
            stats = self._draw_samples(graph, ctx, snapshot, plan, interactive, between_samples, view_id, samples)
            dropped = self.meshes.drop_drawn_arrays()  # what is on the GPU and read by nothing else
            if purpose == "RENDER" or dropped or self.meshes.extracted_this_frame:
                release_freed_memory()  # core/memory.py: an F12's or a new mesh's temporaries
        finally:
            gpu.state.viewport_set(*previous_viewport)
        texture = ctx.textures[graph.output]
        self.frame_passes = [(output, ctx.textures[output.target]) for output in plan.pass_outputs]
        self.pool.end_frame()
        for effect in effects.EFFECTS:
            after_frame = effect.hook("after_frame")
            if after_frame is not None:
                after_frame(snapshot, interactive)
        stats.update(
            size=[width, height],
            purpose=purpose,
            **self.shaders.frame_stats(),  # shaders_compiled, shaders_reloaded, shader_files_changed, ...
            extracted=list(self.meshes.extracted_this_frame),
            tessellated=list(self.meshes.tessellated_this_frame),
            uploaded=list(self.meshes.uploaded_this_frame),
            verified=list(self.meshes.verified_this_frame),
            restored=list(self.meshes.restored_this_frame),  # slim meshes read again (scene/mesh_cache.py)
            mesh_cpu_bytes=self.meshes.resident_bytes,
            freed=self.meshes.freed_this_frame + [f for c in self.effect_caches.values() for f in c.freed_this_frame],
            cached={"meshes": len(self.meshes), **{c.stat_name: len(c) for c in self.effect_caches.values()}},
            objects=len(snapshot.objects),
            holdouts=[o.name for o in snapshot.holdouts],
            hidden_from_camera=[o.name for o in snapshot.shadow_only],
            suns=min(len(snapshot.suns), MAX_SUNS),  # drawn; *_present: in the scene
            suns_present=len(snapshot.suns),
            local_lights=min(len(snapshot.local_lights), MAX_LOCAL_LIGHTS),
            local_lights_present=len(snapshot.local_lights),
            local_light_pairs=local_light_pairs(snapshot),
            slot_fillers=slot_fillers(snapshot),
            shadow_maps=[m.describe() for m in plan.shadow_maps],
            stages=list(plan.stages),
            camera_effects=camera_effect_stats(samples, snapshot),  # depth of field, motion blur
            render_passes=[output.name for output in plan.pass_outputs],
            unsupported_passes=list(snapshot.values.passes.unsupported),
            skipped=snapshot.skipped,
            # each once: an effect's warning of an object or material is made again for each of its instances
            warnings=list(dict.fromkeys(snapshot.warnings + plan.warnings + self.shaders.frame_warnings())),
            invalid_values=list(snapshot.report.issues),  # what the boundary replaced (also in warnings)
            total_ms=(time.perf_counter() - start) * 1000.0,
        )
        for effect in effects.EFFECTS:
            frame_stats = effect.hook("frame_stats")
            if frame_stats is not None:
                stats.update(frame_stats(snapshot, plan))
        self.last_stats = stats
        return texture, stats

    @staticmethod
    def _sample_count(snapshot) -> int:
        """The frame's samples: the render's or the viewport's count; 1 for the pass inspector."""
        counts = snapshot.values.sampling
        if snapshot.values.inspector.stage != "FINAL":
            return 1  # the inspector shows one sample's intermediate targets
        return counts.render_samples if snapshot.values.purpose == "RENDER" else counts.viewport_samples

    def _draw_samples(self, graph, ctx, snapshot, plan, interactive: bool, between_samples, view_id: int,
                      samples) -> dict:
        """The frame's samples (render/sampling.py): all of them at once, or in a viewport redraw one
        more into the accumulation kept while the frame stays the same (viewport_key)."""
        total = samples.total
        if not interactive:
            return sampling.draw_samples(graph, ctx, self.pool, snapshot.values.background, total,
                                         snapshot.values.filter_size, between_samples=between_samples,
                                         pass_outputs=plan.pass_outputs, camera_samples=samples,
                                         full_samples=tuple(plan.full_samples))
        accumulation = self.viewport_samples.pop(view_id, None) or sampling.Accumulation()
        self.viewport_samples[view_id] = accumulation  # the most recent last
        while len(self.viewport_samples) > MAX_VIEWPORTS:
            self.viewport_samples.pop(next(iter(self.viewport_samples))).free()
        key = viewport_key(snapshot, ctx, plan, total, self.scene_updates)
        if key != accumulation.key:
            accumulation.restart(key)
        return sampling.draw_samples(graph, ctx, self.pool, snapshot.values.background, total,
                                     snapshot.values.filter_size, accumulation, per_call=1,
                                     pass_outputs=plan.pass_outputs, camera_samples=samples,
                                     full_samples=tuple(plan.full_samples))

    def _frame_resources(self, snapshot: SceneSnapshot, plan: FramePlan) -> FrameResources:
        """Uniform buffers and textures the passes of this frame share."""
        settings = snapshot.values
        if len(snapshot.suns) > MAX_SUNS:
            plan.warnings.append(f"{len(snapshot.suns)} sun lights: only the first {MAX_SUNS} are used")
        if len(snapshot.local_lights) > MAX_LOCAL_LIGHTS:
            plan.warnings.append(f"{len(snapshot.local_lights)} spot/point/area lights: only the first "
                                 f"{MAX_LOCAL_LIGHTS} are used")
        frame_raw = pack_frame_data(snapshot.camera, settings.ambient, snapshot.suns, snapshot.local_lights,
                                    settings.saturate, plan.shadow_maps, settings.passes.light_groups,
                                    settings.world_light_group, plan.world)
        images = {}
        objects = all_objects(snapshot)
        for ob in objects:  # a shadow-only caster's too: its shadow reads its image's alpha
            for look in ob.materials:
                for image in look.images:
                    if image.name not in images:
                        images[image.name] = self._image_texture(image, plan.warnings)
        effect_blocks = object_effect_blocks(objects)
        return FrameResources(
            frame_raw=frame_raw,
            frame_ubo=uniform_buffer(frame_raw),
            object_effect_blocks=effect_blocks,
            object_ubos=object_uniform_buffers(objects, snapshot.camera.view_projection, effect_blocks,
                                               settings.passes.light_groups),
            view_projection=snapshot.camera.view_projection,
            image_textures={name: tex for name, tex in images.items() if tex is not None},
            white_texture=self.white_texture(),
            fullscreen_batch=self.fullscreen_batch(),
            shadow_textures=self.shadow_textures(plan.shadow_maps),
            filler_textures={**self.filler_textures(objects), **plan.filler_textures},
        )

    def _image_texture(self, image, warnings: list):
        """The image's texture; one magenta texel (what EEVEE draws) when it cannot be loaded."""
        if not image.has_data and image.source == "FILE":
            try:
                image.reload()
            except RuntimeError:
                pass
        if image.size[0] == 0 or image.size[1] == 0:
            warnings.append(f"image '{image.name}' could not be loaded: it is drawn magenta (1, 0, 1), as EEVEE "
                            "draws a missing image")
            return self.one_texel("missing", MISSING_IMAGE)
        return gpu.texture.from_image(image)

    def filler_textures(self, objects) -> dict:
        """The textures the slot fillers of these objects read (a Principled material's split-sum table),
        each made once: none for a frame whose objects use no such filler."""
        out = {}
        for filler in dict.fromkeys(f for ob in objects for f in composition().fillers_of(ob)):
            for name, make in filler.inputs.tables:
                if name not in self._texels:
                    table = np.ascontiguousarray(make(), dtype=np.float32)
                    self._texels[name] = gpu.types.GPUTexture(
                        (table.shape[1], table.shape[0]), format="RGBA32F",
                        data=gpu.types.Buffer("FLOAT", table.size, table.ravel()))
                out[name] = self._texels[name]
        return out

    def white_texture(self):
        return self.one_texel("white", (1.0, 1.0, 1.0))

    def one_texel(self, name: str, rgb) -> object:
        """A 1x1 texture of one opaque colour, made once."""
        if name not in self._texels:
            self._texels[name] = gpu.types.GPUTexture(
                (1, 1), format="RGBA8", data=gpu.types.Buffer("FLOAT", 4, [*rgb, 1.0]))
        return self._texels[name]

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

    def forget_scene_data(self) -> None:
        """Drop everything derived from the scene (undo and file loads replace the data)."""
        self.meshes.clear()
        for cache in self.effect_caches.values():
            cache.clear()

    def free(self) -> None:
        self.shaders.clear()
        self.forget_scene_data()
        self.pool.clear()
        for accumulation in self.viewport_samples.values():
            accumulation.free()
        self.viewport_samples.clear()
        self._texels.clear()
        self._fullscreen_batch = None
        self._no_shadow = None
        self.last_stats = {}
        self.frame_passes = []


def viewport_key(snapshot: SceneSnapshot, ctx: FrameContext, plan: FramePlan, total: int, updates: int) -> tuple:
    """What a viewport accumulation shows: any change (view, lights, settings, a moving wave, an edit
    Blender reported) starts it again."""
    objects = tuple((ob.name, id(ob.entry), ob.model.tobytes(), block.tobytes())
                    for ob, block in zip(snapshot.objects, ctx.resources.object_effect_blocks))
    return (ctx.width, ctx.height, total, updates, ctx.resources.frame_raw, objects, repr(snapshot.values),
            tuple(m.key for m in plan.shadow_maps), repr(snapshot.camera.lens))


def local_light_pairs(snapshot: SceneSnapshot) -> list[int]:
    """[object-light pairs shaded, objects x spot and point lights drawn]: the pairs whose light is in the
    object's list (scene/light_reach.py; linking's receivers), of every pair."""
    count, _areas = area_lights.counts(snapshot.local_lights, MAX_LOCAL_LIGHTS)
    return [sum(len(light_list(o.light_masks[1], count)) for o in snapshot.objects), count * len(snapshot.objects)]


def slot_fillers(snapshot: SceneSnapshot) -> dict:
    """slot -> the effects whose fillers the frame's drawn objects use (draw/composition.py)."""
    used: dict[str, list] = {}
    for ob in snapshot.objects:
        for filler in composition().fillers_of(ob):
            if filler.effect not in used.setdefault(filler.slot, []):
                used[filler.slot].append(filler.effect)
    return used


def _live_object_uids() -> set[int]:
    return {ob.session_uid for ob in bpy.data.objects}


_renderer: Renderer | None = None


def get_renderer() -> Renderer:
    if _renderer is None:
        raise RuntimeError("Shader Demo is not registered: call shaderdemo_addon.register() first")
    return _renderer


def start(begin_frame=None) -> None:
    global _renderer
    _renderer = Renderer(begin_frame)


def stop() -> None:
    global _renderer
    for effect in effects.EFFECTS:
        stop_hook = effect.hook("stop")
        if stop_hook is not None:
            stop_hook()
    if _renderer is not None:
        _renderer.free()
    _renderer = None


def last_frame_stats() -> dict:
    """Statistics of the last frame drawn by any caller (see README: Python API; docs/manual.md for every key)."""
    return dict(_renderer.last_stats) if _renderer is not None else {}
