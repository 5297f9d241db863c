"""Pass inspector: show an intermediate target of this frame full-frame (in the viewport and F12),
remapped for display: depth to grey, normals to colour. Students see how each effect is built,
as the original's "first pass / second pass / final render" pictures did.
GLSL: glsl/inspect_frag.glsl.
"""

from __future__ import annotations

import gpu
import numpy as np

from ..frame_graph import FrameContext, RenderPass, TargetSpec
from ..fullscreen import draw_fullscreen, fullscreen_shader_info

# stage id -> (label, how to find its target, display mode)
STAGES = {
    "FINAL": ("Final Image", None, 0),
    "SCENE_DEPTH": ("Scene Depth", lambda snapshot: "scene_depth", 2),
    "NORMALS": ("Normals", lambda snapshot: "scene_normal", 3),
    "SHADOW_MAP": ("Shadow Map", lambda snapshot: f"shadow_map:{snapshot.shadow_maps[0].light}"
                   if snapshot.shadow_maps else None, 1),
    "BLUR_DOWNSCALE": ("Blur: Downscaled", lambda snapshot: "blur_down", 0),
    "BLUR_HORIZONTAL": ("Blur: Horizontal", lambda snapshot: "blur_h", 0),
    "BLUR_VERTICAL": ("Blur: Vertical", lambda snapshot: "blur_v", 0),
}
OUTPUT = "inspect_output"


def _build_inspect_shader() -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info(
        "inspect_frag.glsl", ("source",),
        (("INT", "mode"), ("VEC2", "inverse_size"), ("VEC4", "inverse_projection_z"),
         ("VEC4", "inverse_projection_w"), ("FLOAT", "far_distance")))


SHADERS = {"inspect": _build_inspect_shader}


def produced_stages(graph, snapshot) -> list[str]:
    """Stages whose target a kept pass of this frame writes (or that the frame was given)."""
    written = {name for p in graph.passes for name in p.writes} | set(graph.provided)
    stages = ["FINAL"]
    for stage, (_label, find, _mode) in STAGES.items():
        if find is not None and find(snapshot) in written:
            stages.append(stage)
    return stages


def passes(snapshot, graph) -> list[RenderPass]:
    snapshot.stages = produced_stages(graph, snapshot)
    stage = snapshot.settings.inspect_stage
    if stage == "FINAL":
        return []
    if stage not in snapshot.stages:
        snapshot.warnings.append(f"inspector: '{STAGES[stage][0]}' was not produced this frame; showing the final image")
        return []
    source, mode = STAGES[stage][1](snapshot), STAGES[stage][2]
    graph.declare(OUTPUT, TargetSpec("RGBA32F", 1.0, clear=False))
    graph.output = OUTPUT
    return [RenderPass("inspect", lambda ctx: draw_inspect(ctx, source, mode), writes=(OUTPUT,), reads=(source,))]


def draw_inspect(ctx: FrameContext, source: str, mode: int) -> None:
    inverse_projection = np.linalg.inv(ctx.snapshot.camera.projection)
    corners = [o.world_bounds() for o in ctx.snapshot.objects]
    eye = ctx.snapshot.camera.position
    far = max((float(np.linalg.norm(c - eye, axis=1).max()) for c in corners), default=1.0)

    def bind(shader):
        shader.uniform_sampler("source", ctx.textures[source])
        shader.uniform_int("mode", mode)
        shader.uniform_float("inverse_size", (1.0 / ctx.width, 1.0 / ctx.height))
        shader.uniform_float("inverse_projection_z", inverse_projection[2].tolist())
        shader.uniform_float("inverse_projection_w", inverse_projection[3].tolist())
        shader.uniform_float("far_distance", far)

    draw_fullscreen(ctx, "inspect", OUTPUT, bind)
