"""The World as light and background, for a World that is not one colour: an Environment Texture's
image (its Mapping as Blender applies it) or a bake of any other tree by Cycles (the Sky Texture),
made once per World change into world-space maps (scene/world_maps.py) and kept in `WorldCache`:

- the diffuse light: spherical harmonics of the World's radiance (EEVEE's L1 by default,
  `DIFFUSE_BANDS`) clamped to its Sun Threshold, and the sun EEVEE takes out of the rest, both in
  the frame block (world_light_lib.glsl: world_ambient, which the surfaces call for the ambient);
- the prefiltered radiance atlas for specular (world_radiance_lib.glsl: world_radiance(direction,
  roughness); bind it with `bind_world_radiance`);
- the background: the World's map, drawn per sample before every surface (`world_background`).

A uniform World makes none of these: the ambient stays its colour and the background the clear colour.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import bpy
import gpu
import numpy as np

from ...core.cache_lifetime import ExpiresUnusedEntries
from ...draw.depth_reconstruction import bind_depth, depth_block
from ...draw.frame_graph import SCENE_COLOR, FrameContext, RenderPass
from ...draw.fullscreen import draw_fullscreen, fullscreen_shader_info
from ...scene import world_maps
from ...scene.world_nodes import BAKE, image_pixels, missing_image_pixels

DIFFUSE_BANDS = 1  # EEVEE's L1 (benchmarks/eevee_world_light.py measures L1 and L2 against it)
BAKE_WIDTH = 512  # a baked World's map: 512 x 256 texels (0.7 degrees)
BAKE_POLL_SECONDS = 0.25  # how often the viewport's timer looks at a running bake

SHADERS = {"world_background": lambda: fullscreen_shader_info(
    "world_background_frag.glsl", ("world_background",), uniform_blocks=(depth_block(),))}


@dataclass(eq=False)
class WorldLight:
    """One World's maps: what the frame block, the background pass and world_radiance() read."""

    key: tuple
    name: str
    kind: str
    diffuse: np.ndarray  # (9, 3) world_ambient()'s coefficients
    sun: world_maps.WorldSun | None
    atlas: np.ndarray  # the prefiltered radiance levels (world_maps.radiance_atlas), float64
    background: object  # GPUTexture: the World's map in world space
    radiance: object  # GPUTexture: the atlas
    build_ms: float
    notes: tuple  # warnings to repeat every frame drawn with it (a missing image)
    stamp: tuple = (0, 0.0)
    built: bool = True  # made this frame (False: from the cache)


def rgba_texture(rgb):
    """An RGBA32F texture of an (h, w, 3) map (alpha 1)."""
    height, width = rgb.shape[:2]
    rgba = np.concatenate([rgb, np.ones((height, width, 1))], axis=-1).astype(np.float32).ravel()
    return gpu.types.GPUTexture((width, height), format="RGBA32F", data=gpu.types.Buffer("FLOAT", rgba.size, rgba))


def start_bake(source):
    """A Cycles bake of the World of `source` (a WorldSource of kind BAKE), running in a process of its own."""
    from ...scene.world_bake import BakeJob  # a Blender process: only when a World needs it
    return BakeJob(source.world, BAKE_WIDTH)


def world_map(source, baked: np.ndarray | None = None) -> tuple[np.ndarray, tuple]:
    """(the World's radiance in world space, notes) of a WorldSource; `baked`: its bake's radiance if
    it has been made already (else a BAKE source is baked here, waiting for it)."""
    if source.kind == BAKE:
        return world_maps.finite_radiance(start_bake(source).wait() if baked is None else baked), ()
    pixels = image_pixels(source.image)
    notes = ()
    if pixels is None:
        name = source.image.name if source.image is not None else "(none)"
        notes = (f"World '{source.world_name}': its Environment Texture's image '{name}' could not be loaded: "
                 "it lights and is drawn magenta (1, 0, 1), as EEVEE draws a missing image",)
        pixels = missing_image_pixels()
    width = world_maps.background_width(pixels.shape[1])
    linear, offset = source.linear, source.offset
    world = world_maps.resample_world(world_maps.finite_radiance(pixels), lambda d: d @ linear.T + offset, width)
    return world_maps.finite_radiance(world * source.strength), notes


def build_world_light(source, baked: np.ndarray | None = None) -> WorldLight:
    start = time.perf_counter()
    world, notes = world_map(source, baked)
    clamped, sun = world_maps.extract_sun(world, source.sun_threshold)
    diffuse = world_maps.diffuse_coefficients(world_maps.project_sh(clamped), DIFFUSE_BANDS)
    atlas = world_maps.radiance_atlas(clamped)
    return WorldLight(source.key, source.world_name, source.kind, diffuse, sun, atlas, rgba_texture(world),
                      rgba_texture(atlas), (time.perf_counter() - start) * 1000.0, notes + source.notes)


class WorldCache(ExpiresUnusedEntries):
    """World maps by their source's key (scene/world_nodes.py): made on a World's first frame and
    after any change of it or its image, kept across frames, F12s and the viewport. A World baked by
    Cycles is baked while the viewport draws on (`pending`: its bakes by key, polled each frame and by
    a timer that redraws the viewports when one ends); F12 waits for it."""

    stat_name = "world_maps"

    def __init__(self) -> None:
        super().__init__()
        self.entries: dict = {}
        self.pending: dict = {}  # key -> BakeJob (scene/world_bake.py)
        self.failed: dict = {}  # key -> the BakeError of a bake that failed (not tried again until the World changes)
        self.uniform: dict = {}  # the uniform World's radiance atlas: its colour and texture

    def get(self, source, wait: bool = True) -> WorldLight | None:
        """The World's maps; None while its bake runs, when not `wait`ing for it."""
        entry = self.entries.get(source.key)
        if entry is None:
            baked = self._bake(source, wait) if source.kind == BAKE else None
            if source.kind == BAKE and baked is None:
                return None
            entry = self.entries[source.key] = build_world_light(source, baked)
        elif not self.used_this_frame(entry.stamp):
            entry.built = False
        entry.stamp = self.use_stamp()
        return entry

    def _bake(self, source, wait: bool) -> np.ndarray | None:
        """The radiance Cycles bakes of the World of `source`: waited for, or None while it runs. A new
        state of a World stops the bake of its previous one (a dragged Sky slider starts one bake at a time)."""
        if source.key in self.failed:
            raise self.failed[source.key]
        job = self.pending.pop(source.key, None)
        for key in [k for k, j in self.pending.items() if j.world_name == source.world_name]:
            self.pending.pop(key).cancel()
        try:
            job = job or start_bake(source)
            baked = job.wait() if wait else job.poll()
        except RuntimeError as error:
            self.failed[source.key] = error
            raise
        if baked is None:
            self.pending[source.key] = job
            _watch_bakes(self)
        return baked

    def radiance_texture(self, world: WorldLight | None, ambient):
        """world_radiance()'s atlas for a frame: its World's, or one of the uniform World's colour
        (made once per colour)."""
        if world is not None:
            return world.radiance
        rgb = tuple(float(c) for c in np.asarray(ambient, dtype=np.float64)[:3])
        if self.uniform.get("rgb") != rgb:
            self.uniform = {"rgb": rgb, "texture": rgba_texture(np.broadcast_to(rgb, world_maps.ATLAS_SHAPE))}
        return self.uniform["texture"]

    def image_changed(self, names) -> None:
        """Images repainted or reloaded (an Image update): the maps made from them go."""
        for key in [k for k in self.entries if any(_uses_image(k, name) for name in names)]:
            self.freed_this_frame.append(f"world '{self.entries.pop(key).name}'")

    def end_frame(self) -> None:
        now = time.monotonic()
        for key in [k for k, e in self.entries.items() if self.unused_long_enough(e.stamp, now)]:
            self.freed_this_frame.append(f"world '{self.entries.pop(key).name}'")

    def __len__(self) -> int:
        return len(self.entries)

    def clear(self) -> None:
        self.entries.clear()
        self.uniform = {}
        for job in self.pending.values():
            job.cancel()
        self.pending.clear()
        self.failed.clear()


_watched: list = []  # the caches whose bakes the timer watches


def _watch_bakes(cache: WorldCache) -> None:
    if cache not in _watched:
        _watched.append(cache)
    if not bpy.app.timers.is_registered(_bake_tick):
        bpy.app.timers.register(_bake_tick, first_interval=BAKE_POLL_SECONDS)


def _bake_tick():
    """Redraw the 3D views once a bake they wait for has ended (their next frame then builds its maps);
    ends itself when no bake runs."""
    if any(not job.running() for cache in _watched for job in cache.pending.values()):
        wm = bpy.context.window_manager
        for window in (wm.windows if wm is not None else []):
            for area in window.screen.areas:
                if area.type == "VIEW_3D":
                    area.tag_redraw()
    _watched[:] = [cache for cache in _watched if any(job.running() for job in cache.pending.values())]
    return BAKE_POLL_SECONDS if _watched else None


def stop() -> None:
    """Unregister: no timer left, no bake left running."""
    if bpy.app.timers.is_registered(_bake_tick):
        bpy.app.timers.unregister(_bake_tick)
    for cache in _watched:
        cache.clear()
    _watched.clear()


Cache = WorldCache


def _uses_image(key, name: str) -> bool:
    return repr(name) in repr(key)  # the image's name as the key holds it (world_nodes.image_state)


def plan(snapshot, frame_plan, cache: WorldCache) -> None:
    source = snapshot.values.world_source
    if source is None:
        return
    try:
        frame_plan.world = cache.get(source, wait=not snapshot.interactive)
    except RuntimeError as error:  # a bake that failed: the World's viewport colour, said
        frame_plan.warnings.append(f"{error}: the ambient and background use its Viewport Display colour")
        return
    if frame_plan.world is None:  # a viewport's bake still running: drawn again when it ends
        frame_plan.warnings.append(f"World '{source.world_name}': Cycles is baking its light: until it ends the "
                                   "ambient and background use its Viewport Display colour")
        return
    frame_plan.warnings.extend(frame_plan.world.notes)
    values = snapshot.values
    if "Env" in values.passes.names or values.world_light_group in values.passes.light_groups:
        frame_plan.warnings.append(f"World '{source.world_name}': the Env pass and its light group's background "
                                   "hold its Viewport Display colour, not its texture")
    if frame_plan.world.sun is not None and source.sun_shadow:
        frame_plan.warnings.append(f"World '{source.world_name}': its sun (the light above its Sun Threshold) casts "
                                   "no shadow here (World > Sun > Shadow is on)")


def passes(snapshot, frame_plan, graph) -> list[RenderPass]:
    world = frame_plan.world
    if world is None or not snapshot.values.world_background:
        return []
    return [RenderPass("world_background", lambda ctx: draw_background(ctx, world), writes=(SCENE_COLOR,))]


def draw_background(ctx: FrameContext, world: WorldLight) -> None:
    def bind(shader):
        shader.uniform_sampler("world_background", world.background)
        return bind_depth(shader, ctx)

    draw_fullscreen(ctx, "world_background", SCENE_COLOR, bind)


def bind_world_radiance(shader, texture) -> None:
    """Bind world_radiance_lib.glsl's atlas (WorldCache.radiance_texture of the frame's plan.world)."""
    shader.uniform_sampler("world_radiance_atlas", texture)


def frame_stats(snapshot, frame_plan) -> dict:
    world = frame_plan.world
    if world is None:
        return {"world_light": None}
    return {"world_light": {"world": world.name, "kind": world.kind, "bands": DIFFUSE_BANDS,
                            "sun": None if world.sun is None else [float(v) for v in world.sun.irradiance],
                            "built": world.built, "build_ms": round(world.build_ms, 2)}}
