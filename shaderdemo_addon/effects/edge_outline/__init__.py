"""Screen-space outline: a distance field of the outlined objects' silhouettes (jump flood on the
GPU) gives each pixel outside them its distance to the nearest one, so the outline is drawn at
any width from 1 to 256 pixels, anti-aliased, in the nearest object's colour and width; inner
lines (creases, depth steps, two outlined objects meeting) come from the frame's normals and
depth. It runs, and the surface passes write normals (alpha: the object's palette slot), only
when some object uses it. GLSL: outline_seed_frag.glsl, outline_flood_frag.glsl (the jump
flood), outline_edges_frag.glsl (the composite), outline_palette.glsl. When the frame makes the
Outline render pass (effects/outline: outline_pass_asked), the composite draws its lines into the
pass's target too, premultiplied over the hulls there (the variant "outline_edges_pass").
"""

from __future__ import annotations

import math

import gpu
import numpy as np

from ...draw.frame_data import uniform_buffer
from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass, TargetSpec, framebuffer
from ...draw.fullscreen import draw_fullscreen, draw_fullscreen_into, fullscreen_shader_info
from ...draw.depth_reconstruction import bind_depth, depth_block
from ...core.glsl_source import glsl_define, load_glsl
from ..lit.surface_variants import NORMALS_TARGET
from ..outline import OUTLINE_PASS, outline_pass_asked

DEPTH_THRESHOLD = 0.05  # a 5 % jump in view depth is an edge
CREASE_ANGLE = math.radians(40.0)  # normals further apart than this are a crease
MAX_SCREEN_OUTLINES = glsl_define("outline_palette.glsl", "MAX_SCREEN_OUTLINES")  # palette slots
SEEDS = ("outline_seeds_a", "outline_seeds_b")  # the jump flood's ping-pong: nearest seed x, y, slot
SEED_SPEC = TargetSpec("RGBA32F", clear=False)  # full-screen passes write every texel


def _build_seed_shader() -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info("outline_seed_frag.glsl", ("normal_texture",))


def _build_flood_shader() -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info("outline_flood_frag.glsl", ("seed_texture",), (("INT", "flood_step"),))


def _build_edge_shader(write_pass: bool = False) -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info(
        "outline_edges_frag.glsl", ("normal_texture", "depth_texture", "seed_texture"),
        (("FLOAT", "depth_threshold"), ("FLOAT", "crease_cosine")),
        defines=("WRITE_PASS_OUTLINE",) if write_pass else (),
        uniform_blocks=((load_glsl("outline_palette.glsl"), "OutlinePalette", "palette"), depth_block()),
        outputs=("out_color", "out_outline") if write_pass else ("out_color",))


SHADERS = {"outline_seeds": _build_seed_shader, "outline_flood": _build_flood_shader,
           "outline_edges": _build_edge_shader, "outline_edges_pass": lambda: _build_edge_shader(True)}


def screen_outline_ids(snapshot) -> dict[int, int]:
    """Object index -> 1-based palette slot, for objects with a screen-space outline."""
    ids = {}
    for ob in snapshot.objects:
        if ob.values is not None and ob.values.outline.enabled and ob.values.outline.mode == "SCREEN":
            ids[ob.index] = min(len(ids) + 1, MAX_SCREEN_OUTLINES)
    return ids


def flood_steps(width: float) -> list[int]:
    """The jump flood's steps for outlines up to `width` pixels: the power of two at or above it,
    halving down to 1, then 1 again (JFA+1: mends most of the flood's rare misses)."""
    top = 1 << max(0, math.ceil(math.log2(max(width, 1.0))))
    steps = []
    while top >= 1:
        steps.append(top)
        top //= 2
    return steps + [1]


def plan(snapshot, frame_plan, _cache) -> None:
    """The outlined objects' palette slots, which the surface passes write into the normals target."""
    frame_plan.outline_ids = screen_outline_ids(snapshot)
    if frame_plan.outline_ids:
        frame_plan.surface_outputs.add(NORMALS_TARGET)


def passes(snapshot, plan, graph) -> list[RenderPass]:
    if not plan.outline_ids:  # (the inspector's normals view alone needs no edge pass)
        return []
    ids, frame = plan.outline_ids, graph.color_input()
    widest = max(float(ob.values.outline.width) for ob in snapshot.objects if ob.index in ids)
    for name in SEEDS:
        graph.declare(name, SEED_SPEC)
    steps = flood_steps(widest)
    nearest = SEEDS[len(steps) % 2]  # where the last flood pass writes
    targets = (frame, OUTLINE_PASS) if outline_pass_asked(plan) else (frame,)
    return [RenderPass("outline_flood", lambda ctx: draw_flood(ctx, steps), writes=SEEDS, reads=(NORMALS_TARGET,)),
            RenderPass("outline_edges", lambda ctx: draw_edges(ctx, ids, targets, nearest), writes=targets,
                       reads=(NORMALS_TARGET, SCENE_DEPTH, nearest))]


def pack_palette(snapshot, outline_ids: dict) -> bytes:
    data = np.zeros((MAX_SCREEN_OUTLINES + 1, 4), np.float32)
    for ob in snapshot.objects:
        slot = outline_ids.get(ob.index)
        if slot:
            data[slot, :3] = ob.values.outline.color[:3]
            data[slot, 3] = float(ob.values.outline.width)  # pixels, 1..256 (outline.prepare_objects)
    return data.tobytes()


def draw_flood(ctx: FrameContext, steps: list[int]) -> None:
    """Seeds from the normals target's slots into SEEDS[0], then one flood pass per step,
    ping-ponging between the two targets."""
    def bind_seeds(shader):
        shader.uniform_sampler("normal_texture", ctx.textures[NORMALS_TARGET])

    draw_fullscreen(ctx, "outline_seeds", SEEDS[0], bind_seeds)
    for index, step in enumerate(steps):
        source, target = SEEDS[index % 2], SEEDS[(index + 1) % 2]

        def bind_flood(shader, source=source, step=step):
            shader.uniform_sampler("seed_texture", ctx.textures[source])
            shader.uniform_int("flood_step", step)

        draw_fullscreen(ctx, "outline_flood", target, bind_flood)


def draw_edges(ctx: FrameContext, outline_ids: dict, targets: tuple, nearest: str) -> None:
    """The outline colour over the frame (targets[0]), premultiplied: outside the silhouettes by
    distance, inner lines inside them (the rest discarded); over the Outline pass too (targets[1])."""
    def bind(shader):
        palette = uniform_buffer(pack_palette(ctx.snapshot, outline_ids))
        shader.uniform_block("palette", palette)
        shader.uniform_sampler("normal_texture", ctx.textures[NORMALS_TARGET])
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        shader.uniform_sampler("seed_texture", ctx.textures[nearest])
        shader.uniform_float("depth_threshold", DEPTH_THRESHOLD)
        shader.uniform_float("crease_cosine", math.cos(CREASE_ANGLE))
        return palette, bind_depth(shader, ctx)

    shader = ctx.shaders.get("outline_edges_pass" if len(targets) > 1 else "outline_edges")
    draw_fullscreen_into(framebuffer(ctx, targets), ctx.textures[targets[0]], shader, ctx.resources.fullscreen_batch,
                         bind, blend="ALPHA_PREMULT")
    ctx.count_draw(1)


def silhouette_distance(silhouette: np.ndarray, chunk: int = 1 << 22) -> np.ndarray:
    """float64 reference: each pixel's exact Euclidean distance (pixel centres) to the nearest pixel
    of the mask `silhouette` (0 on it; inf with no mask). Brute force over the mask's boundary
    pixels (the nearest mask pixel of any outside pixel is on it), in chunks of ~`chunk` pairs."""
    mask = np.asarray(silhouette, bool)
    distance = np.zeros(mask.shape)
    padded = np.pad(mask, 1)
    inner = padded[:-2, 1:-1] & padded[2:, 1:-1] & padded[1:-1, :-2] & padded[1:-1, 2:]
    by, bx = np.nonzero(mask & ~inner)
    oy, ox = np.nonzero(~mask)
    if len(by) == 0:
        distance[~mask] = np.inf
        return distance
    best = np.empty(len(oy))
    step = max(1, chunk // len(by))
    for start in range(0, len(oy), step):
        y, x = oy[start:start + step, None], ox[start:start + step, None]
        best[start:start + step] = np.min((y - by) ** 2 + (x - bx) ** 2, axis=1)
    distance[oy, ox] = np.sqrt(best)
    return distance
