"""Pass inspector: show an intermediate target of this frame full-frame (in the viewport and F12),
remapped for display: depth to grey, normals to colour, the outline hulls over white. Students see how each effect is built,
as the original's "first pass / second pass / final render" pictures did. The Render Pass stage shows
any render pass for the compositor the frame can make (shown_pass.py). GLSL: inspect_frag.glsl.
"""

from __future__ import annotations

import gpu
import numpy as np

from typing import Callable, NamedTuple

from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass, TargetSpec
from ...draw.fullscreen import draw_fullscreen, fullscreen_shader_info
from ...draw.depth_reconstruction import bind_depth, depth_block
from ...core.glsl_source import glsl_enum
from ..lit.surface_variants import CASCADE_TARGET, LIGHT_TARGET, NORMALS_TARGET, cascade_slot
from ..outline import HULL_TARGET
from ..shadows import shadow_target
from .shown_pass import ask_shown_pass, display, shown_output, shown_pass_name

SURFACE_PASSES = ("lit_objects", "cel_objects")
# How inspect_frag.glsl shows a target (INSPECT_MODE_COLOR ... there): as is, a shadow map's depth as grey,
# the scene depth as grey by view distance, normals as colour, coverage over white.
# Render passes: Depth (view distance) as grey, a value as grey, indices as false colours, positions as colour.
DISPLAY_MODES = glsl_enum("INSPECT_MODE", {"COLOR": 0, "SHADOW_DEPTH": 1, "SCENE_DEPTH": 2, "NORMALS": 3,
                                          "COVERAGE": 4, "PASS_DEPTH": 5, "PASS_VALUE": 6, "PASS_INDEX": 7,
                                          "PASS_POSITION": 8})


class Stage(NamedTuple):
    label: str
    description: str
    target: Callable | None  # (snapshot, plan) -> the target's name (None: the final image)
    mode: str  # how inspect_frag.glsl shows it: a DISPLAY_MODES name
    on_demand: tuple = ()  # passes that write the target only when it is shown: its stage exists if they ran


def _shown_shadow_map(snapshot, plan) -> str | None:
    """The target of the map the Shadow Map stage shows: the Map setting's, or the last one there is."""
    if not plan.shadow_maps:
        return None
    index = min(max(snapshot.values.inspector.shadow_map - 1, 0), len(plan.shadow_maps) - 1)
    return shadow_target(plan.shadow_maps[index])


def _shown_pass_target(snapshot, plan) -> str | None:
    output = shown_output(snapshot, plan)
    return output.target if output is not None else None


STAGES = {
    "FINAL": Stage("Final Image", "The finished frame", None, "COLOR"),
    "SCENE_DEPTH": Stage("Scene Depth", "The camera's depth buffer as grey (near bright)", lambda s, p: SCENE_DEPTH,
                         "SCENE_DEPTH"),
    "NORMALS": Stage("Normals", "World normals as colour (the surface passes write them for this)",
                     lambda s, p: NORMALS_TARGET, "NORMALS", SURFACE_PASSES),
    "LIGHT_INTENSITY": Stage("Light Intensity", "The light reaching each surface: ambient + lights with their "
                             "shadows, before the base colour and the cel bands", lambda s, p: LIGHT_TARGET, "COLOR",
                             SURFACE_PASSES),
    "OUTLINE_HULL": Stage("Outline Hull", "The inverted hulls drawn alone over white (the outline's first pass)",
                          lambda s, p: HULL_TARGET, "COVERAGE", ("outline_hulls",)),
    "SHADOW_MAP": Stage("Shadow Map", "A shadow-casting light's depth map as grey (Map picks the light): a sun's "
                        "cascades side by side, 2 x 2 for 3-4", _shown_shadow_map, "SHADOW_DEPTH"),
    "SHADOW_CASCADES": Stage("Shadow Cascades", "The image tinted by the first sun's cascade at each point: red, "
                             "green, blue, yellow from near to far; mixed in the blend bands; white where none",
                             lambda s, p: CASCADE_TARGET if cascade_slot(p) >= 0 else None, "COLOR",
                             SURFACE_PASSES),
    "BLUR_DOWNSCALE": Stage("Blur: Downscaled", "The frame after the blur's downscale pass", lambda s, p: "blur_down",
                            "COLOR"),
    "BLUR_HORIZONTAL": Stage("Blur: Horizontal", "After the horizontal blur pass", lambda s, p: "blur_h", "COLOR"),
    "BLUR_VERTICAL": Stage("Blur: Vertical", "After the vertical blur pass", lambda s, p: "blur_v", "COLOR"),
    "RENDER_PASS": Stage("Render Pass", "A render pass for the compositor (Pass picks it), made for this view "
                         "if the view layer does not ask for it", _shown_pass_target, "COLOR"),
}
OUTPUT = "inspect_output"


def _build_inspect_shader() -> gpu.types.GPUShaderCreateInfo:
    return fullscreen_shader_info(
        "inspect_frag.glsl", ("source",),
        (("INT", "mode"), ("INT", "component"), ("VEC2", "inverse_size"), ("FLOAT", "far_distance")),
        uniform_blocks=(depth_block(),))


SHADERS = {"inspect": _build_inspect_shader}


def produced_stages(graph, snapshot, plan) -> list[str]:
    """Stages whose target a kept pass of this frame writes (or that the frame was given), those a
    pass that ran writes when asked, and the Render Pass stage when its pass can be made (the effects
    make it when asked: shown_pass.py)."""
    written = {name for p in graph.passes for name in p.writes} | set(graph.provided)
    ran = {p.name for p in graph.passes}
    stages = ["FINAL"]
    for stage, info in STAGES.items():
        if stage == "RENDER_PASS":
            stages += [stage] if shown_pass_name(snapshot, plan) is not None else []
            continue
        target = info.target(snapshot, plan) if info.target is not None else None
        if target is not None and (target in written or ran.intersection(info.on_demand)):
            stages.append(stage)
    return stages


# The surface passes' extra outputs a stage shows (lit writes them only when asked)
STAGE_SURFACE_OUTPUTS = {"NORMALS": NORMALS_TARGET, "LIGHT_INTENSITY": LIGHT_TARGET, "SHADOW_CASCADES": CASCADE_TARGET}


def plan(snapshot, frame_plan, _cache) -> None:
    """Ask the surface passes for the target the shown stage needs (the cascades': a sun's map), the
    effects for the render pass it shows."""
    if snapshot.values.inspector.stage == "RENDER_PASS":
        ask_shown_pass(snapshot, frame_plan)
    output = STAGE_SURFACE_OUTPUTS.get(snapshot.values.inspector.stage)
    if output is not None and (output != CASCADE_TARGET or cascade_slot(frame_plan) >= 0):
        frame_plan.surface_outputs.add(output)


def passes(snapshot, plan, graph) -> list[RenderPass]:
    plan.stages = produced_stages(graph, snapshot, plan)
    stage = snapshot.values.inspector.stage
    if stage == "FINAL":
        return []
    source, mode = STAGES[stage].target(snapshot, plan), STAGES[stage].mode
    if stage not in plan.stages or source is None:
        shown = STAGES[stage].label if stage != "RENDER_PASS" else \
            f"the render pass {shown_pass_name(snapshot, plan) or snapshot.values.inspector.render_pass}"
        plan.warnings.append(f"inspector: '{shown}' was not produced this frame; showing the final image")
        return []
    mode, component = display(snapshot, plan) if stage == "RENDER_PASS" else (mode, -1)
    graph.declare(OUTPUT, TargetSpec("RGBA32F", 1.0, clear=False))
    graph.push_color(OUTPUT)
    return [RenderPass("inspect", lambda ctx: draw_inspect(ctx, source, mode, component), writes=(OUTPUT,),
                       reads=(source,))]


def draw_inspect(ctx: FrameContext, source: str, mode: str, component: int = -1) -> None:
    corners = [o.world_bounds() for o in ctx.snapshot.objects]
    eye = ctx.snapshot.camera.position
    far = max((float(np.linalg.norm(c - eye, axis=1).max()) for c in corners), default=1.0)

    def bind(shader):
        shader.uniform_sampler("source", ctx.textures[source])
        shader.uniform_int("mode", DISPLAY_MODES[mode])
        shader.uniform_int("component", component)
        shader.uniform_float("inverse_size", (1.0 / ctx.width, 1.0 / ctx.height))
        shader.uniform_float("far_distance", far)
        return bind_depth(shader, ctx)

    draw_fullscreen(ctx, "inspect", OUTPUT, bind)
