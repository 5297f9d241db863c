"""Blended materials (Render Method: Blended): drawn after every opaque surface (the lit and cel
passes), object by object from the farthest to the nearest (by the view depth of each object's
bounds centre), with premultiplied-alpha blending and no depth writes, so what is behind shows
through and a transparent film keeps exact premultiplied alpha. Each object is drawn by its own
surface family's shader (lit_frag.glsl or cel_frag.glsl), which premultiplies
(surface_lib.glsl: surface_final_color).
"""

from __future__ import annotations

import numpy as np

from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, RenderPass, framebuffer, set_pass_state
from .. import cel, lit
from ..lit import draw_order
from ..shadows import shadow_target


def surface_families() -> dict:
    """shading model -> its surface family."""
    return {**{model: lit.SURFACE_FAMILY for model in lit.SHADING_MODELS}, "CEL": cel.SURFACE_FAMILY}


def object_variants(snapshot, plan, objects, render_passes=None) -> list:
    """The surface variant that draws each of `objects` this frame (lit.surface_variant): its shading
    model's family, its slot fillers; `render_passes` (lit.PassWrites) for a render-pass draw."""
    families = surface_families()
    return [lit.surface_variant(families[o.shading_model], snapshot, plan, o, render_passes) for o in objects]


def draw_blended(ctx, variants: list, objects) -> None:
    """The Blended materials of each of `objects` by its variant (object_variants) into the bound
    framebuffer, one object a draw in the given order (each with its own depth-only draw first)."""
    for variant, ob in zip(variants, objects):
        shader = lit.bind_surface_shader(ctx, variant)
        lit.draw_run(ctx, shader, variant, [ob], blended=True)


def surface_groups(variants: list, objects) -> list:
    """Consecutive objects of one variant (object_variants), each group cut into instanced runs
    (lit.surface_runs): what draw_groups draws, made once a frame."""
    return lit.surface_runs(draw_order.consecutive(zip(variants, objects)))


def draw_groups(ctx, groups) -> None:
    """The materials that are not Blended of surface_groups' runs into the bound framebuffer."""
    for variant, runs in groups:
        shader = lit.bind_surface_shader(ctx, variant)
        for run in runs:
            lit.draw_run(ctx, shader, variant, run, blended=False)


def back_to_front(snapshot, objects) -> list:
    """`objects` from the farthest to the nearest: the view depth of their world bounds' centres."""
    view = snapshot.camera.view
    depths = [float((view @ np.append(o.world_bounds().mean(axis=0), 1.0))[2]) for o in objects]
    return [objects[i] for i in np.argsort(depths, kind="stable")]  # view space looks down -Z


def passes(snapshot, plan, graph) -> list[RenderPass]:
    """One pass when some drawn object has a Blended material; none otherwise."""
    families = surface_families()
    objects = [o for o in snapshot.objects if o.shading_model in families and o.entry.arrays.triangle_count
               and any(o.material(i).blended for i in o.entry.arrays.triangles_by_material)]
    if not objects:
        return []
    ordered = back_to_front(snapshot, objects)
    variants = object_variants(snapshot, plan, ordered)
    reads = tuple(shadow_target(m) for m in plan.shadow_maps)

    def draw(ctx) -> None:
        fb = framebuffer(ctx, (SCENE_COLOR,), SCENE_DEPTH)  # only the colour blends
        with fb.bind():
            set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS_EQUAL", depth_write=False,
                           blend="ALPHA_PREMULT")
            draw_blended(ctx, variants, ordered)
            set_pass_state(fb, ctx.width, ctx.height)  # leave blending off for the passes after

    return [RenderPass("blended_objects", draw, writes=(SCENE_COLOR,), reads=(SCENE_DEPTH, *reads), sparse=True)]
