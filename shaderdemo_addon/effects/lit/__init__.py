"""The LIT pass: every object shaded by suns (additive Lambert), spot and point lights and ambient;
and what every surface family's pass shares: drawing objects grouped by their variant
(surface_variants.py: the typed key), one draw per material.

GLSL: lit_vert.glsl, lit_frag.glsl (here), glsl/lib/lighting_lib.glsl (lit_color), surface_lib.glsl.
"""

from __future__ import annotations

import gpu
import numpy as np

from ...draw.composition import FillerInputs, SlotFiller
from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, TargetSpec, framebuffer, set_pass_state
from ...draw import instancing
from ...draw.frame_data import MAX_LOCAL_LIGHTS
from ...draw.mesh_buffers import mesh_buffers
from ...scene.light_reach import light_list
from .material_uniforms import set_material_uniforms, set_principled_inputs
from .surface_variants import (NORMALS_TARGET, SURFACE_OUTPUTS, SurfaceFamily, SurfaceVariant, extra_targets,
                               surface_variant)
from ...core.glsl_source import glsl_enum
from ..shadows import shadow_target
from .bsdf import lut
from . import draw_order

SHADING_MODELS = glsl_enum("SHADING_MODEL", {"LIT": 0, "UNLIT": 1})  # GLSL: SHADING_MODEL_LIT, _UNLIT


SURFACE_FAMILY = SurfaceFamily("lit", "lit_frag.glsl")
TARGETS = {name: TargetSpec("RGBA16F") for name in SURFACE_OUTPUTS}
# lit_shading x: the object's SHADING_MODELS code (lit_frag.glsl); light_links: the frame's suns that
# light it (light linking's receivers, scene/light_linking.py), 16 bits a component (exact in a float):
# x suns 0-15, y suns 16-31; z how many spot and point lights are in its list (scene/light_reach.py); w the
# area lights that light it (bit j: the frame's area light j);
# local_light_list: their indices, 4 bits each, 4 to a component (lighting_lib.glsl: object_local_light)
OBJECT_DATA = (("VEC4", "lit_shading"), ("VEC4", "light_links"), ("VEC4", "local_light_list"))


def draws_principled(ob) -> bool:
    """A Lit object with a Principled material (in the Blender light units: the snapshot keeps their
    specular there only): its variants compile the Principled shading, others never pay for it."""
    return ob.shading_model == "LIT" and any(look.bsdf is not None for look in ob.materials)


# The shading slot: principled_lib.glsl's model, its per-material inputs and its split-sum table (bsdf.py)
SLOT_FILLERS = (SlotFiller("shading", "principled_shading", "principled_lib.glsl", draws_principled,
                           inputs=FillerInputs(push_constants=(("VEC4", "bsdf_params"), ("VEC4", "bsdf_tint")),
                                               tables=(("bsdf_lut", lut),)),
                           set_material=set_principled_inputs),)


def object_data(ob) -> np.ndarray:
    suns, local, areas = ob.light_masks
    lights = light_list(local, MAX_LOCAL_LIGHTS)
    packed = [float(sum(i << (4 * j) for j, i in enumerate(lights[k:k + 4]))) for k in range(0, MAX_LOCAL_LIGHTS, 4)]
    return np.array([float(SHADING_MODELS.get(ob.shading_model, 0)), 0.0, 0.0, 0.0,
                     float(suns & 0xFFFF), float((suns >> 16) & 0xFFFF), float(len(lights)), float(areas & 0xFFFF), *packed])


def variant_groups(family: SurfaceFamily, snapshot, plan, objects) -> list[tuple[SurfaceVariant, list]]:
    """`objects` by the variant that draws each (their slot fillers differ), in the order of their first
    object, each group in the objects' order."""
    groups: dict[SurfaceVariant, list] = {}
    for ob in objects:
        groups.setdefault(surface_variant(family, snapshot, plan, ob), []).append(ob)
    return list(groups.items())


def surface_pass(name: str, family: SurfaceFamily, objects, snapshot, plan) -> RenderPass:
    """A pass drawing `objects`; it also writes the normals and light targets when a screen outline
    or the inspector needs them, and reads the frame's shadow maps when there are any."""
    groups, moved = draw_order.ordered_groups(variant_groups(family, snapshot, plan, objects), snapshot, plan)
    plan.draw_order[name] = {"moved": moved, "shader_binds": len(groups)}
    extra = extra_targets(plan)
    plan.warnings.extend(missing_attribute_warnings(objects))
    plan.warnings.extend(lost_highlight_warnings(objects, snapshot.local_lights))
    if plan.world is not None and any(reflects_sharply(look.bsdf) for ob in objects if draws_principled(ob)
                                      for look in ob.materials):
        plan.warnings.append(WORLD_REFLECTION)
    reads = tuple(shadow_target(m) for m in plan.shadow_maps)
    grouped = surface_runs(groups, extra, plan.outline_ids)
    return RenderPass(name, lambda ctx: draw_surfaces(ctx, grouped, extra, plan.outline_ids),
                      writes=(SCENE_COLOR, SCENE_DEPTH, *extra), reads=reads, sparse=not extra)


def surface_runs(groups, extra=(), outline_ids=None) -> list[tuple[SurfaceVariant, list]]:
    """Each variant group's objects cut into instanced runs (draw/instancing.py): one mesh's instances
    with the same materials (and, when the normals target is written, the same outline id) are one draw
    per material."""
    def key(ob):
        return id(ob.materials), outline_ids.get(ob.index, 0) if NORMALS_TARGET in extra else 0

    return [(variant, instancing.runs(objects, key)) for variant, objects in groups]


def missing_attribute_warnings(objects) -> list[str]:
    """One warning per object and material that reads a colour attribute its mesh does not have
    (point or corner): those draw the material's colour factor alone."""
    out = []
    for ob in objects:
        arrays = ob.entry.arrays
        for index in arrays.triangles_by_material:
            look = ob.material(index)
            if look.color_attribute is not None and (look.color_attribute or arrays.default_color) \
                    not in arrays.corner_colors:
                out.append(f"object '{ob.name}': its material reads the colour attribute "
                           f"'{look.color_attribute or '(default)'}', which its mesh does not have as a point or "
                           "corner colour: the material's colour is drawn without it")
    return out


def reflects_sharply(bsdf) -> bool:
    """A Principled specular layer glossier than roughness 0.5 somewhere (a metal, glass or a dielectric
    specular; the lowest roughness and highest metallic and specular an image of it gives):
    where a textured World's image would show in it, which ours draws blurred (WORLD_REFLECTION)."""
    if bsdf is None:
        return False
    mapped = bsdf.maps.value_range if bsdf.maps is not None else lambda name, ior: None
    roughness = (mapped("Roughness", bsdf.ior) or (bsdf.roughness,))[0]
    metallic = (mapped("Metallic", bsdf.ior) or (0.0, bsdf.metallic))[1]
    specular = (mapped("Specular IOR Level", bsdf.ior) or (0.0, bsdf.specular_level))[1]
    return roughness < 0.5 and (metallic > 0.0 or bsdf.transmission > 0.0 or specular > 0.0)


WORLD_REFLECTION = ("the World's reflections in Principled materials are its diffuse light around the reflection "
                    "(blurred), not its image")


def lost_highlight_warnings(objects, local_lights) -> list[str]:
    """An object drawn Principled whose other materials have none: those draw no Blinn-Phong highlight of
    a light's Spot and Point > Specular (the Principled variant has no Lambert path), named."""
    if not any(light.specular_strength > 0.0 for light in local_lights):
        return []
    return [f"object '{ob.name}': its materials without a Principled BSDF draw no Spot and Point highlight beside "
            "its Principled material (their diffuse alone)" for ob in objects
            if draws_principled(ob) and any(look.bsdf is None for look in ob.materials)]


def frame_stats(snapshot, plan) -> dict:
    """draw_order: the surface passes' rule (draw_order.py); draw_order_passes: per pass, the objects it
    drew elsewhere than the snapshot's order grouped by variant had them, and its shader binds."""
    return {"draw_order": draw_order.DRAW_ORDER, "draw_order_passes": dict(plan.draw_order)}


def passes(snapshot, plan, graph) -> list[RenderPass]:
    """One pass that draws every LIT/UNLIT object with faces; none when there is nothing to draw."""
    objects = [o for o in snapshot.objects if o.shading_model in SHADING_MODELS and o.entry.arrays.triangle_count]
    if not objects:
        return []
    return [surface_pass("lit_objects", SURFACE_FAMILY, objects, snapshot, plan)]


def draw_surfaces(ctx: FrameContext, groups, extra=(), outline_ids=None) -> None:
    """Draw the opaque, clipped and dithered materials of each group's runs with its variant
    (surface_runs), one draw per material and run; what a shading model needs per object is in its
    object block (OBJECT_DATA). Blended materials are drawn later, back to front (effects/blended)."""
    fb = framebuffer(ctx, (SCENE_COLOR, *extra), SCENE_DEPTH)
    with fb.bind():
        # LESS: where two surfaces' depths are equal in float32 (closer than it can tell apart), the first
        # drawn stays, as in Workbench (measured: benchmarks/workbench_depth.py)
        set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS", depth_write=True)
        for variant, runs in groups:
            shader = bind_surface_shader(ctx, variant)
            bound = {}  # the material whose push constants the shader holds (one mesh's instances share it)
            for run in runs:
                draw_run(ctx, shader, variant, run, extra, outline_ids, blended=False, bound=bound)


def bind_surface_shader(ctx: FrameContext, variant: SurfaceVariant):
    """Bind a surface shader variant with the frame's uniform block, shadow maps and its fillers' lookup tables."""
    shader = ctx.shaders.get(variant.name, variant.build)
    shader.bind()
    shader.uniform_block("frame", ctx.resources.frame_ubo)
    for slot, texture in enumerate(ctx.resources.shadow_textures[:variant.shadows.count]):
        shader.uniform_sampler(f"shadow_map_{slot}", texture)
    for name in variant.filler_tables:
        shader.uniform_sampler(name, ctx.resources.filler_textures[name])
    return shader


def draw_run(ctx: FrameContext, shader, variant: SurfaceVariant, run, extra=(), outline_ids=None,
             blended: bool = False, bound: dict | None = None) -> None:
    """Draw a run's batches (instancing.runs: one mesh, its materials, its culling) whose materials are
    (or, blended=False, are not) Blended, each with its material's Backface Culling, one draw per
    material for the whole run; a Blended one with Show Backface off only where it is the object's
    nearest surface (a depth-only draw first, then the colour where the depth is equal, as EEVEE's
    prepass does: its runs are of one object). Materials that draw nothing (a Volume output alone) are
    left out. `bound`: the material last set on this bound shader (its push constants are not set again
    for the next run)."""
    ob = run[0]
    mesh_gpu = mesh_buffers(ctx.meshes, ob.entry, ob.name)
    instancing.bind(ctx, shader, run)
    if NORMALS_TARGET in extra:
        shader.uniform_float("outline_id", float(outline_ids.get(ob.index, 0)))
    for material_index, batch in mesh_gpu.triangle_batches.items():
        look = ob.material(material_index)
        if look.blended != blended or not look.drawn:
            continue
        if look.batch_attribute is not None or look.tangent_uv_map is not None:
            batch = mesh_gpu.material_batch(ob.entry.arrays, material_index, look.batch_attribute,
                                            look.tangent_uv_map) or batch
        has_attribute = look.color_attribute is not None and \
            (look.color_attribute or ob.entry.arrays.default_color) in ob.entry.arrays.corner_colors
        last = bound.get("material") if bound is not None else None
        if last is None or last[0] is not look or last[1] != has_attribute:
            set_material_uniforms(shader, look, ctx.resources, has_attribute)
            for filler in variant.fillers:
                if filler.set_material is not None:
                    filler.set_material(shader, look, ctx.resources)
            if bound is not None:
                bound["material"] = (look, has_attribute)
        gpu.state.face_culling_set(back_faces(ob) if look.backface_culling else "NONE")
        triangles = len(ob.entry.arrays.triangles_by_material[material_index])
        if blended and not look.show_backface:
            gpu.state.color_mask_set(False, False, False, False)
            gpu.state.depth_mask_set(True)
            instancing.draw(ctx, shader, batch, run, triangles)
            gpu.state.color_mask_set(True, True, True, True)
            gpu.state.depth_mask_set(False)
        instancing.draw(ctx, shader, batch, run, triangles)
    gpu.state.face_culling_set("NONE")


def back_faces(ob) -> str:
    """The culling mode that drops an object's back faces: 'BACK', or 'FRONT' for a mirrored object
    (a negative scale turns its faces' winding around on screen, as Blender's draw code reverses)."""
    return "FRONT" if ob.mirrored else "BACK"


def shade_reference(normals, base_rgb, suns, ambient, saturate: bool = True,
                    positions=None, local_lights=(), view_dirs=None) -> np.ndarray:
    """float64 reference of lit_color(): base x clamp(ambient + suns + local diffuse) + specular, clamped.

    normals, positions, view_dirs: (..., 3), unit normals and directions towards the viewer;
    base_rgb broadcastable to (..., 3); suns: SunLight list; local_lights: LocalLight list.
    """
    from ..local_lights import local_light_reference

    normals = np.asarray(normals, dtype=np.float64)
    light = np.broadcast_to(np.asarray(ambient, dtype=np.float64), normals.shape).copy()
    for sun in suns:
        n_dot_l = np.clip(normals @ np.asarray(sun.direction_to_light, dtype=np.float64), 0.0, None)
        light += n_dot_l[..., None] * np.asarray(sun.color, dtype=np.float64) * sun.diffuse_factor
    specular = np.zeros_like(light)
    for local in local_lights:
        diffuse, highlight = local_light_reference(normals, positions, view_dirs, local)
        light += diffuse
        specular += highlight
    light = np.clip(light, 0.0, 1.0) if saturate else np.clip(light, 0.0, 1e30)
    color = light * np.asarray(base_rgb, dtype=np.float64) + specular
    return np.clip(color, 0.0, 1.0) if saturate else np.clip(color, 0.0, 1e30)
