"""Frame graph: the passes a frame needs, the targets they read and write, and what ran.

Effects contribute `RenderPass`es; the graph allocates each pass's targets lazily from
a pool (so a pass that does not run allocates nothing), clears a target on its first
write, times every pass (GPU-synced) and records the statistics.

The post chain: the frame's colour is in one target at a time, `color_input()` (SCENE_COLOR
until a post effect moves it). An effect that reads the frame and writes a new image into a
target of its own calls `push_color(target)`; one that draws over the frame draws into
`color_input()` (blending as it needs). Effects add their passes in registry order, so that is
the chain's order, and the frame's output is whatever holds the colour at the end.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from functools import cached_property
from typing import Callable

import gpu
import numpy as np

SCENE_COLOR = "scene_color"  # what the scene passes draw into; cleared to the background (TargetSpec.background)
SCENE_DEPTH = "scene_depth"
BYTES_PER_TEXEL = {"RGBA32F": 16, "RGBA16F": 8, "RGBA8": 4, "DEPTH_COMPONENT32F": 4, "R32F": 4, "RG32F": 8}


@dataclass(frozen=True)
class TargetSpec:
    """A render target: format, size as a fraction of the frame, and whether its first write
    needs a clear (full-screen passes overwrite every texel and need none), to the frame's
    background (`background`: the scene colour, a light group of the World) or else to 0."""

    format: str
    scale: float = 1.0
    clear: bool = True
    background: bool = False

    @property
    def is_depth(self) -> bool:
        return self.format.startswith("DEPTH")


FRAME, SAMPLE, RESOLVE = "frame", "sample", "resolve"  # RenderPass.stage (render/sampling.py)


@dataclass
class RenderPass:
    """One pass. `stage` says how often it runs in a frame of several samples (render/sampling.py):
    FRAME once, before the samples (it does not see the camera's jitter: shadow maps); SAMPLE once
    per jittered sample (surfaces, outlines, widgets); RESOLVE once, on the accumulated image (blur).
    `sparse`: a later sample may draw it only where the first sample's image changes
    (render/sparse_samples.py): it draws depth-tested geometry (a fragment at the near plane's depth
    is never drawn over) into the scene colour and depth and draws the same at every sample but for the
    jitter. A pass that is not sparse makes every sample shade every pixel."""

    name: str
    run: Callable[["FrameContext"], None]
    writes: tuple[str, ...]
    reads: tuple[str, ...] = ()
    stage: str = SAMPLE
    sparse: bool = False


class TexturePool:
    """GPU textures reused across frames, keyed by (width, height, format).

    Textures not used during a frame are released at its end, so a resize or a
    disabled effect does not keep memory alive.
    """

    def __init__(self) -> None:
        self._free: dict[tuple, list] = {}
        self._in_use: list[tuple[tuple, object]] = []

    def acquire(self, width: int, height: int, fmt: str):
        key = (width, height, fmt)
        free = self._free.get(key)
        texture = free.pop() if free else gpu.types.GPUTexture((width, height), format=fmt)
        self._in_use.append((key, texture))
        return texture

    def end_frame(self) -> None:
        self._free = {}
        for key, texture in self._in_use:
            self._free.setdefault(key, []).append(texture)
        self._in_use = []

    def clear(self) -> None:
        self._free.clear()
        self._in_use.clear()


@dataclass(frozen=True)
class FrameResources:
    """The GPU objects every pass of a frame shares (made by the renderer once per frame)."""

    frame_ubo: object  # FrameData (frame_data.glsl): camera, ambient, lights, shadow maps
    object_ubos: object  # frame_data.ObjectBlocks: the ObjectData of every object, by DrawObject.index
    image_textures: dict  # image name -> GPU texture, for materials' Image Texture nodes
    white_texture: object  # 1x1 white: an untextured material's sampler
    fullscreen_batch: object  # one triangle covering the target (fullscreen.py)
    shadow_textures: list  # the MAX_SHADOWS sampler slots: this frame's maps, 1x1 depth elsewhere
    frame_raw: bytes = b""  # frame_ubo's bytes (a sample re-packs only the camera: frame_data.with_view_projection)
    view_projection: object = None  # the camera's world -> clip this sample (jittered), in the object blocks too
    object_effect_blocks: list = field(default_factory=list)  # the object effects' part of each ObjectData, once a frame
    filler_textures: dict = field(default_factory=dict)  # slot fillers' sampler name -> texture (SlotFiller.samplers)


@dataclass(frozen=True, eq=False)
class SampleCamera:
    """Which sample of the frame a pass draws, and the camera it is drawn with: this sample's view and
    projection (jittered by a sub-pixel offset in a frame of several samples: render/sampling.py; with
    depth of field, the view moved onto the sample's lens point and the projection sheared to keep the
    focus plane; with motion blur, the camera where it is at the sample's time: render/sample_cameras.py)
    and the camera's own projection. FRAME and RESOLVE passes, and a frame of one sample, see index 0
    and the camera's own view and projection. float64 4x4 matrices, row-major."""

    index: int  # 0 .. count - 1
    count: int  # the frame's samples (1: nothing is jittered)
    view: np.ndarray  # world -> view
    projection: np.ndarray  # view -> clip, this sample's
    view_projection: np.ndarray  # world -> clip, this sample's (what its surfaces were drawn with)
    camera_projection: np.ndarray  # view -> clip, the camera's own (un-jittered)
    camera_view_projection: np.ndarray  # world -> clip, the camera's own
    offset: tuple = (0.0, 0.0)  # this sample's jitter in pixels (x right, y up)
    lens: tuple = (0.0, 0.0)  # this sample's point of the aperture, scene units (the camera's x, y)
    time: float | None = None  # this sample's fraction of the shutter (0 open, 1 close); None: no motion blur

    @classmethod
    def of_camera(cls, camera, index: int = 0, count: int = 1) -> "SampleCamera":
        """A sample seen through the camera's own projection (scene/camera.py CameraView)."""
        return cls(index, count, camera.view, camera.projection, camera.view_projection, camera.projection,
                   camera.view_projection)

    @property
    def jittered(self) -> bool:
        return tuple(self.offset) != (0.0, 0.0)

    @cached_property
    def view_to_world(self) -> np.ndarray:
        """inverse(view): the camera's axes and position."""
        return np.linalg.inv(np.asarray(self.view, dtype=np.float64))

    @cached_property
    def inverse_view_projection(self) -> np.ndarray:
        """inverse(this sample's view-projection): clip -> world."""
        return np.linalg.inv(np.asarray(self.view_projection, dtype=np.float64))

    @cached_property
    def camera_inverse_view_projection(self) -> np.ndarray:
        """inverse(the camera's own view-projection)."""
        return np.linalg.inv(np.asarray(self.camera_view_projection, dtype=np.float64))


@dataclass
class FrameContext:
    """What a pass may use: the snapshot, shaders, meshes, targets and the counters; `sample`: the
    sample it draws and that sample's camera (set by render/sampling.py before any pass runs)."""

    snapshot: object
    shaders: object
    meshes: object
    width: int
    height: int
    textures: dict[str, object] = field(default_factory=dict)
    draw_calls: int = 0
    triangles: int = 0
    instanced_draws: int = 0  # draws of several objects' instances (draw/instancing.py)
    instanced_objects: int = 0  # the objects those draws drew
    resources: FrameResources | None = None  # the GPU objects the frame's passes share
    sample: SampleCamera | None = None  # the sample being drawn, its index and projections

    def count_draw(self, triangles: int, instances: int = 1) -> None:
        """One draw call of `triangles` in all; `instances` > 1: an instanced draw of that many objects."""
        self.draw_calls += 1
        self.triangles += triangles
        if instances > 1:
            self.instanced_draws += 1
            self.instanced_objects += instances


class FrameGraph:
    def __init__(self, targets: dict[str, TargetSpec]) -> None:
        self.targets = targets
        self.passes: list[RenderPass] = []
        self.provided: dict[str, object] = {}
        self._color = SCENE_COLOR
        self.color_before: list[str] = []  # per pass: where the frame's colour was when it was added

    def color_input(self) -> str:
        """The target that holds the frame's colour so far: what a post effect reads or draws over."""
        return self._color

    def push_color(self, target: str) -> None:
        """From here on the frame's colour is in `target` (a post effect wrote its image there)."""
        if target not in self.targets:
            raise KeyError(f"push_color: undeclared target '{target}'")
        self._color = target

    @property
    def output(self) -> str:
        """The frame's result: the colour at the end of the chain."""
        return self._color

    def add(self, render_pass: RenderPass, color_before: str | None = None) -> None:
        """Add a pass; `color_before`: where the frame's colour was before its effect's passes were
        made (an effect may push the colour before returning them), else where it is now."""
        for name in (*render_pass.writes, *render_pass.reads):
            if name not in self.targets:
                raise KeyError(f"pass '{render_pass.name}' uses undeclared target '{name}'")
        self.passes.append(render_pass)
        self.color_before.append(self._color if color_before is None else color_before)

    def declare(self, name: str, spec: TargetSpec) -> None:
        """Add a target an effect's passes use (allocated only if a kept pass touches it)."""
        self.targets[name] = spec

    def provide(self, name: str, texture, spec: TargetSpec) -> None:
        """A target that lives across frames (a shadow map): used as is, neither pooled nor cleared."""
        self.targets[name] = spec
        self.provided[name] = texture

    def execute(self, ctx: FrameContext, pool: TexturePool, clear_color: tuple, passes=None,
                stats: dict | None = None) -> dict:
        """Run the passes in order (or only `passes`, a part of them: render/sampling.py runs a frame's
        passes in parts, into one `stats`); returns the statistics of this frame."""
        if stats is None:
            stats = self.begin(ctx)
        for render_pass in self.passes if passes is None else passes:
            start = time.perf_counter()
            for name in (*render_pass.reads, *render_pass.writes):
                if name not in ctx.textures:
                    self._allocate(name, ctx, pool, clear_color, stats)
            draws, triangles = ctx.draw_calls, ctx.triangles
            instanced = (ctx.instanced_draws, ctx.instanced_objects)
            render_pass.run(ctx)
            _sync(ctx.textures[render_pass.writes[0]])
            if render_pass.name not in stats["ms"]:
                stats["passes"].append(render_pass.name)
                stats["pass_draw_calls"][render_pass.name] = ctx.draw_calls - draws  # one run's (every run's)
                stats["pass_triangles"][render_pass.name] = ctx.triangles - triangles
                stats["pass_instanced"][render_pass.name] = (ctx.instanced_draws - instanced[0],
                                                             ctx.instanced_objects - instanced[1])
            stats["ms"][render_pass.name] = stats["ms"].get(render_pass.name, 0.0) + (time.perf_counter() - start) * 1000.0
            stats["pass_runs"][render_pass.name] = stats["pass_runs"].get(render_pass.name, 0) + 1
        gpu.state.depth_test_set("NONE")
        gpu.state.depth_mask_set(False)
        gpu.state.face_culling_set("NONE")
        gpu.state.blend_set("NONE")
        # What one image takes, as a user reads it: every pass once (a sample's surfaces, the frame's
        # shadow maps, the resolve), whatever the sample count; all the samples' draws beside it.
        stats["draw_calls"] = sum(stats["pass_draw_calls"].values())
        stats["triangles"] = sum(stats["pass_triangles"].values())
        stats["draw_calls_all_samples"] = ctx.draw_calls
        stats["triangles_all_samples"] = ctx.triangles
        # of draw_calls: the instanced draws (draw/instancing.py) and how many objects they drew
        stats["instanced_draws"] = sum(draws for draws, _ in stats["pass_instanced"].values())
        stats["instanced_objects"] = sum(objects for _, objects in stats["pass_instanced"].values())
        return stats

    def begin(self, ctx: FrameContext) -> dict:
        """The frame's statistics, started: the provided targets bound, a background pass added when
        nothing draws the output."""
        stats = {"passes": [], "ms": {}, "pass_runs": {}, "pass_draw_calls": {}, "pass_triangles": {}, "textures": [],
                 "pass_instanced": {}, "draw_calls": 0, "triangles": 0, "draw_calls_all_samples": 0,
                 "triangles_all_samples": 0, "instanced_draws": 0, "instanced_objects": 0}
        for name, texture in self.provided.items():
            ctx.textures[name] = texture
            stats["textures"].append({"name": name, "size": [texture.width, texture.height],
                                      "format": self.targets[name].format,
                                      "bytes": texture.width * texture.height * BYTES_PER_TEXEL.get(texture.format, 4)})
        if not any(self.output in p.writes for p in self.passes):
            self.passes.insert(0, RenderPass("background", lambda c: None, writes=(self.output,), sparse=True))
            self.color_before.insert(0, self.output)
        return stats

    def target(self, name: str, ctx: FrameContext, pool: TexturePool, clear_color: tuple, stats: dict):
        """The texture of target `name`, allocated (and cleared) first if no pass has touched it yet."""
        if name not in ctx.textures:
            self._allocate(name, ctx, pool, clear_color, stats)
        return ctx.textures[name]

    def clear_targets(self, ctx: FrameContext, clear_color: tuple) -> None:
        """Clear the pooled targets a pass cleared on first write again (the next sample draws anew)."""
        for name, texture in ctx.textures.items():
            spec = self.targets.get(name)
            if name not in self.provided and spec is not None and (spec.is_depth or spec.clear):
                clear_texture(texture, tuple(clear_color) if spec.background else (0.0, 0.0, 0.0, 0.0))

    def _allocate(self, name: str, ctx: FrameContext, pool: TexturePool, clear_color: tuple, stats: dict) -> None:
        spec = self.targets[name]
        width = max(1, round(ctx.width * spec.scale))
        height = max(1, round(ctx.height * spec.scale))
        texture = pool.acquire(width, height, spec.format)
        if spec.is_depth or spec.clear:
            clear_texture(texture, tuple(clear_color) if spec.background else (0.0, 0.0, 0.0, 0.0))
        ctx.textures[name] = texture
        stats["textures"].append({
            "name": name, "size": [width, height], "format": spec.format,
            "bytes": width * height * BYTES_PER_TEXEL.get(spec.format, 16),
        })


def texture_framebuffer(texture):
    """A framebuffer over one texture, in the depth slot for a depth format (made per use:
    framebuffers belong to a GPU context)."""
    if texture.format.startswith("DEPTH"):
        return gpu.types.GPUFrameBuffer(depth_slot=texture)
    return gpu.types.GPUFrameBuffer(color_slots=(texture,))


def clear_texture(texture, color: tuple = (0.0, 0.0, 0.0, 0.0)) -> None:
    """Clear a colour target to `color`, a depth target to 1, through a framebuffer.

    Not GPUTexture.clear: it goes through a framebuffer the texture keeps from the GPU
    context that first used it, and in another context (F12 and the viewport each have
    their own) it silently clears nothing (measured on 5.0.1: a pooled target kept the
    previous frame, so F12 after render_image returned that frame's image)."""
    fb = texture_framebuffer(texture)
    with fb.bind():
        if texture.format.startswith("DEPTH"):
            fb.clear(depth=1.0)
        else:
            fb.clear(color=color)


def _sync(texture) -> None:
    """Wait for the GPU: a one-texel read-back, so pass times are real, not queued."""
    fb = texture_framebuffer(texture)
    with fb.bind():
        if texture.format.startswith("DEPTH"):
            fb.read_depth(0, 0, 1, 1)
        else:
            fb.read_color(0, 0, 1, 1, 4, 0, "FLOAT")


def set_pass_state(fb, width: int, height: int, depth_test: str = "LESS_EQUAL", depth_write: bool = True,
                   culling: str = "NONE", blend: str = "NONE") -> None:
    """Set the GPU state a pass needs and make sure it reaches the driver.

    Blender only sends state that differs from what it believes is current, and after
    an animation render (`-a`) that belief can be stale (measured: depth testing was
    silently off, so back faces showed through). Setting different values, applying
    them with an empty clear, then the wanted values forces every one to be sent.
    """
    gpu.state.viewport_set(0, 0, width, height)
    gpu.state.depth_test_set("ALWAYS" if depth_test == "NONE" else "NONE")
    gpu.state.depth_mask_set(not depth_write)
    gpu.state.face_culling_set("BACK" if culling == "NONE" else "NONE")
    gpu.state.blend_set("ALPHA" if blend == "NONE" else "NONE")
    fb.clear()  # clears nothing; applies the state above
    gpu.state.depth_test_set(depth_test)
    gpu.state.depth_mask_set(depth_write)
    gpu.state.face_culling_set(culling)
    gpu.state.blend_set(blend)


def framebuffer(ctx: FrameContext, color: tuple[str, ...], depth: str | None = None):
    """A framebuffer over the named targets (made per frame: framebuffers are per GPU context)."""
    return gpu.types.GPUFrameBuffer(
        depth_slot=ctx.textures[depth] if depth else None,
        color_slots=tuple(ctx.textures[name] for name in color),
    )


def read_pixels(texture) -> np.ndarray:
    """(H, W, 4) float32 of a colour target, rows bottom-up as the GPU stores them: a writable view
    of a Buffer made for this call (the array keeps it alive), not a copy (8 MB at 960x540)."""
    width, height = texture.width, texture.height
    buffer = gpu.types.Buffer("FLOAT", width * height * 4)
    fb = gpu.types.GPUFrameBuffer(color_slots=(texture,))
    with fb.bind():
        fb.read_color(0, 0, width, height, 4, 0, "FLOAT", data=buffer)
    return np.frombuffer(buffer, dtype=np.float32).reshape(height, width, 4)
