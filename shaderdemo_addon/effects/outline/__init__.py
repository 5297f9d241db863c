"""Outlines: the original's inverted hull, drawn as one extra draw of the object's own vertex
and index buffers (plus a buffer of smoothed normals), front faces culled.

Works on low-poly meshes with hard edges (a cube): the hull is pushed out along normals
averaged over corners at the same position, so it has no gaps at the corners; on a silhouette
edge the push is mitred in screen space from the faces meeting there, so the outline is as
wide as asked on hard edges too (hull.py: hull_attributes; a cube's was 0.58-0.71 of it).
Width is in world units or in screen pixels (converted at each vertex's depth). The screen-space alternative lives in
effects/edge_outline/. GLSL: outline_vert.glsl, outline_frag.glsl.

The Outline render pass (when the frame is asked for it: plan.render_passes): the outlines alone as
they are drawn over the image, premultiplied colour and alpha, in OUTLINE_PASS (0 where none is
drawn). The hulls write it as a second output of the same depth-tested draw (the shader variant
"outline_hull_pass", used only then), so a hull behind another surface is not in it; the screen-space
outline composites its lines into it too (effects/edge_outline).
"""

from __future__ import annotations

import dataclasses

import gpu
import numpy as np

from ...draw import instancing
from ...draw.frame_data import object_vertex_glsl, scene_shader_info
from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, TargetSpec, framebuffer, set_pass_state
from ...draw.pass_outputs import AVERAGE, PassOutput
from ...core.glsl_source import load_glsl
from ...scene.boundary import Report
from .hull import BYTES_KEY, DERIVED_KEY, HULL_FACE_SLOTS, HULL_PUSH_CAP, hull_batches
from .settings import checked_pixel_width, in_pixels

HULL_TARGET = "outline_hull"  # the hulls drawn alone, only when the inspector shows them
HULL_DEPTH = "outline_hull_depth"
OUTLINE_PASS_NAME = "Outline"  # the render pass (scene/render_passes.py: OURS)
OUTLINE_PASS = "pass_outline"  # its target: premultiplied colour and alpha of the outlines alone
TARGETS = {OUTLINE_PASS: TargetSpec("RGBA32F")}  # cleared to 0


def outline_pass_asked(plan) -> bool:
    """Whether this frame makes the Outline pass; the first effect to ask lists it in plan.pass_outputs
    (averaged over the samples as Combined is)."""
    if OUTLINE_PASS_NAME not in plan.render_passes:
        return False
    if not any(o.name == OUTLINE_PASS_NAME for o in plan.pass_outputs):
        plan.pass_outputs.append(PassOutput(OUTLINE_PASS_NAME, OUTLINE_PASS, (0, 1, 2, 3), AVERAGE))
    return True


def _build_outline_shader(write_pass: bool = False) -> gpu.types.GPUShaderCreateInfo:
    info = scene_shader_info(("WRITE_PASS_OUTLINE",) if write_pass else ())
    info.push_constant("VEC4", "outline_color")
    info.push_constant("VEC2", "viewport_size")
    info.push_constant("FLOAT", "outline_width")
    info.push_constant("FLOAT", "outline_normal_sign")
    info.push_constant("INT", "outline_in_pixels")
    info.push_constant("FLOAT", "outline_mitre_limit")
    info.push_constant("FLOAT", "outline_depth_offset")
    info.push_constant("INT", "outline_smoothed")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(1, "VEC4", "hull")
    info.vertex_in(2, "VEC4", "hull_a")
    info.vertex_in(3, "VEC4", "hull_b")
    info.vertex_in(4, "VEC4", "hull_c")
    info.define("HULL_PUSH_CAP", repr(float(HULL_PUSH_CAP)))  # hull.py: compact_hull's scales
    info.define("HULL_FACE_SLOTS", str(HULL_FACE_SLOTS))
    info.fragment_out(0, "VEC4", "out_color")
    if write_pass:
        info.fragment_out(1, "VEC4", "out_outline")
    info.vertex_source(object_vertex_glsl("outline_vert.glsl"))
    info.fragment_source(load_glsl("outline_frag.glsl"))
    return info


SHADERS = {"outline_hull": _build_outline_shader, "outline_hull_pass": lambda: _build_outline_shader(True)}


def prepare_objects(objects, frame) -> list:
    """Widths in pixels (the screen-space mode, the hull's pixel mode) within 1..256, else clamped
    with a warning (settings.py: checked_pixel_width); instances share their original's record."""
    report = frame.report if frame.report is not None else Report(frame.warnings)
    checked: dict[int, object] = {}
    result = []
    for ob in objects:
        outline = ob.values.outline if ob.values is not None else None
        if outline is None or not outline.enabled or not in_pixels(outline):
            result.append(ob)
            continue
        key = id(ob.values)
        if key not in checked:
            width = checked_pixel_width(outline, ob.name, report)
            checked[key] = ob.values if width == outline.width else ob.values.replaced(
                outline=dataclasses.replace(outline, width=width))
        result.append(ob if checked[key] is ob.values else dataclasses.replace(ob, values=checked[key]))
    return result


def hull_objects(snapshot) -> list:
    return [o for o in snapshot.objects if o.values is not None and o.values.outline.enabled
            and o.values.outline.mode == "HULL" and o.entry.arrays.triangle_count]


def passes(snapshot, plan, graph) -> list[RenderPass]:
    objects = hull_objects(snapshot)
    asked = outline_pass_asked(plan)
    runs = instancing.runs(objects, key=lambda o: id(o.values))  # one mesh's instances, one setting; once a frame
    if not objects:  # the pass, if asked, holds what it was cleared to until a screen outline draws
        return [RenderPass("outline_pass", lambda ctx: None, writes=(OUTLINE_PASS,))] if asked else []
    if asked:
        hulls = [RenderPass("outline_hulls", lambda ctx: draw_hulls(ctx, runs, outline_pass=True),
                            writes=(SCENE_COLOR, SCENE_DEPTH, OUTLINE_PASS))]
    else:
        hulls = [RenderPass("outline_hulls", lambda ctx: draw_hulls(ctx, runs), writes=(SCENE_COLOR, SCENE_DEPTH),
                            sparse=True)]
    if snapshot.values.inspector.stage == "OUTLINE_HULL":  # the original's "first pass" picture
        graph.declare(HULL_TARGET, TargetSpec("RGBA16F"))
        graph.declare(HULL_DEPTH, TargetSpec("DEPTH_COMPONENT32F"))
        hulls.append(RenderPass("outline_hull_alone", lambda ctx: draw_hulls(ctx, runs, HULL_TARGET, HULL_DEPTH),
                                writes=(HULL_TARGET, HULL_DEPTH)))
    return hulls


def draw_hulls(ctx: FrameContext, runs, color: str = SCENE_COLOR, depth: str = SCENE_DEPTH,
               outline_pass: bool = False) -> None:
    """The hulls of `runs` (instancing.runs of the hull objects) into `color` and `depth`; with
    `outline_pass` into OUTLINE_PASS too (the same draw)."""
    shader = ctx.shaders.get("outline_hull_pass" if outline_pass else "outline_hull")
    fb = framebuffer(ctx, (color, OUTLINE_PASS) if outline_pass else (color,), depth)
    with fb.bind():
        for run in runs:
            ob = run[0]
            mirrored = np.linalg.det(ob.model[:3, :3]) < 0.0  # mirrored winding: the hull's front is its back
            set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS_EQUAL", depth_write=True,
                           culling="BACK" if mirrored else "FRONT")
            shader.bind()
            shader.uniform_block("frame", ctx.resources.frame_ubo)
            instancing.bind(ctx, shader, run)
            settings = ob.values
            shader.uniform_float("outline_color", (*settings.outline.color[:3], 1.0))
            shader.uniform_float("viewport_size", (float(ctx.width), float(ctx.height)))
            shader.uniform_float("outline_width", float(settings.outline.width))
            shader.uniform_float("outline_normal_sign", -1.0 if mirrored else 1.0)
            shader.uniform_int("outline_in_pixels", int(settings.outline.width_mode == "PIXELS"))
            shader.uniform_float("outline_mitre_limit", float(settings.outline.mitre_limit))
            shader.uniform_float("outline_depth_offset", float(settings.outline.depth_offset))
            shader.uniform_int("outline_smoothed", int(settings.outline.hull_normals == "SMOOTHED"))
            for material, batch in hull_batches(ctx.meshes, ob.entry, ob.name).items():
                instancing.draw(ctx, shader, batch, run, len(ob.entry.arrays.triangles_by_material[material]))


def frame_stats(snapshot, frame_plan) -> dict:
    """outline_hull_bytes: the size of the hull buffers of the meshes this frame outlines, each once."""
    entries = {id(o.entry): o.entry for o in hull_objects(snapshot)}
    return {"outline_hull_bytes": sum(e.derived.get(BYTES_KEY, 0) for e in entries.values())}


def mesh_arrays_needed(entry, values, frame_values) -> bool:
    """The hull is made from the mesh's corners once (scene/mesh_cache.py keeps them till then)."""
    return values is not None and values.outline.enabled and values.outline.mode == "HULL" \
        and DERIVED_KEY not in entry.derived
