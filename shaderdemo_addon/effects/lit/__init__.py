"""The LIT pass: every object shaded by suns (additive Lambert), spot and point lights and ambient.

GLSL: lit_vert.glsl, lit_frag.glsl (here), glsl/lib/lighting_lib.glsl (lit_color).
"""

from __future__ import annotations

from dataclasses import dataclass

import gpu
import numpy as np

from ...draw.frame_data import MAX_LOCAL_LIGHTS, MAX_SUNS, scene_shader_info
from ...draw.frame_graph import SCENE_COLOR, SCENE_DEPTH, FrameContext, RenderPass, TargetSpec, framebuffer, set_pass_state
from ...draw.mesh_buffers import mesh_buffers
from .material_uniforms import set_material_uniforms
from ...core.glsl_source import glsl_enum, load_glsl
from ..shadows import shadow_target

SHADING_MODELS = glsl_enum("SHADING_MODEL", {"LIT": 0, "UNLIT": 1})  # GLSL: SHADING_MODEL_LIT, _UNLIT


def build_surface_shader(fragment: str, push_constants=(), defines=()) -> gpu.types.GPUShaderCreateInfo:
    """A shader drawing mesh surfaces: lit_vert.glsl (wave, transforms) + the given fragment body.

    push_constants: extra (type, name) or (type, name, array_size) beyond the material's."""
    interface = gpu.types.GPUStageInterfaceInfo("surface_interface")
    interface.smooth("VEC3", "v_world_position")
    interface.smooth("VEC3", "v_normal")
    interface.smooth("VEC2", "v_uv")
    interface.smooth("VEC4", "v_color")
    info = scene_shader_info(defines)
    info.push_constant("VEC4", "base_color")  # material_uniforms.py: the material's inputs
    info.push_constant("VEC4", "emission")  # rgb: added after lighting; w: the alpha clip threshold
    info.push_constant("INT", "material_mode")
    info.push_constant("INT", "receive_shadows")
    for constant in push_constants:
        info.push_constant(*constant)
    info.sampler(0, "FLOAT_2D", "base_texture")
    shadow_count = next((int(d[1]) for d in defines if isinstance(d, tuple) and d[0] == "SHADOW_COUNT"), 0)
    for slot in range(shadow_count):
        info.sampler(1 + slot, "DEPTH_2D", f"shadow_map_{slot}")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(1, "VEC3", "nor")
    info.vertex_in(2, "VEC2", "uv")
    info.vertex_in(3, "VEC4", "col")  # a colour attribute, in the batches of materials that use one
    info.vertex_out(interface)
    if "RENDER_PASSES" in defines:  # a draw of the render passes alone (effects/render_passes)
        render_pass_outputs(info, defines)
    else:
        info.fragment_out(0, "VEC4", "out_color")
    if "WRITE_NORMALS" in defines:
        info.fragment_out(1, "VEC4", "out_normal")
        info.push_constant("FLOAT", "outline_id")
    if "WRITE_LIGHT" in defines:
        info.fragment_out(2 if "WRITE_NORMALS" in defines else 1, "VEC4", "out_light")
    if "WRITE_CASCADE" in defines:
        info.fragment_out(1 + ("WRITE_NORMALS" in defines) + ("WRITE_LIGHT" in defines), "VEC4", "out_cascade")
    info.vertex_source(load_glsl("lit_vert.glsl"))
    info.fragment_source(load_glsl(fragment))
    return info


def render_pass_outputs(info, defines) -> None:
    """The outputs of a render-pass draw, in the order of its defines: out_pass_<name> for each
    WRITE_PASS_<NAME>, then out_group_<k> for each light group it writes (surface_lib.glsl)."""
    names = [f"out_{d[len('WRITE_'):].lower()}" for d in defines if isinstance(d, str) and d.startswith("WRITE_PASS_")]
    groups = next((int(d[1]) for d in defines if isinstance(d, tuple) and d[0] == "LIGHT_GROUP_COUNT"), 0)
    outputs = [*names, *(f"out_group_{k}" for k in range(groups))]
    for slot, name in enumerate(outputs):
        info.fragment_out(slot, "VEC4", name)
    info.define("FIRST_PASS_OUTPUT", outputs[0])


NORMALS_TARGET = "scene_normal"  # world normal + outline id, only when a screen-space outline asks
LIGHT_TARGET = "scene_light"  # the light reaching each surface, only when the inspector shows it
CASCADE_TARGET = "scene_cascade"  # the shading tinted by the first sun's cascades, for the inspector
SURFACE_OUTPUTS = (NORMALS_TARGET, LIGHT_TARGET, CASCADE_TARGET)  # in fragment-output order
TARGETS = {name: TargetSpec("RGBA16F") for name in SURFACE_OUTPUTS}


def cascade_slot(plan) -> int:
    """The slot of the first sun's map, whose cascades the inspector's cascade view shows; -1: none."""
    return next((m.slot for m in plan.shadow_maps if m.is_sun), -1)


def extra_targets(snapshot, plan) -> tuple[str, ...]:
    """The surface passes' outputs beyond colour and depth this frame, in fragment-output order: those
    another effect asked for in its plan hook (plan.surface_outputs)."""
    return tuple(name for name in SURFACE_OUTPUTS if name in plan.surface_outputs)


@dataclass(frozen=True)
class SurfaceFamily:
    """A surface shader family (lit, cel): one fragment body whose members surface_variant() builds
    per frame (light counts, normals, shadow maps); an effect with one holds it as SURFACE_FAMILY."""

    name: str
    fragment: str
    push_constants: tuple = ()
    defines: tuple = ()


def surface_variant(family: SurfaceFamily, snapshot, plan, render_passes: tuple = ()) -> tuple[str, callable]:
    """(variant name, builder) for this frame: compile-time sun, local-light and shadow-map counts,
    shadow filter and which maps are cascaded (llvmpipe runs both sides of every branch and unrolls
    only constant loops: 2-6x faster), plus the normals, light and cascade outputs when a
    screen-space outline or the inspector needs them; or, given `render_passes` (the defines of a
    render-pass draw, effects/render_passes), those outputs alone."""
    maps = plan.shadow_maps
    cascaded = sum(1 << m.slot for m in maps if m.cascaded)  # which slots take the cascade path
    bands = any(c.blend > 0 for m in maps if m.cascaded for c in m.cascades)
    return surface_variant_for(family, min(len(snapshot.suns), MAX_SUNS), min(len(snapshot.local_lights), MAX_LOCAL_LIGHTS),
                               len(maps), maps[0].filter_code if maps else 0,  # one scene setting
                               () if render_passes else extra_targets(snapshot, plan), cascaded, bands,
                               cascade_slot(plan), render_passes)


def surface_variant_for(family: SurfaceFamily, suns: int, local: int, shadows: int, shadow_filter: int,
                        outputs: tuple[str, ...] = (), cascaded: int = 0, blend_bands: bool = False,
                        cascade_output_slot: int = -1, render_passes: tuple = ()) -> tuple[str, callable]:
    """(variant name, builder) of one member of a surface family: `outputs` as extra_targets() gives
    them, `cascaded` a bit per cascaded shadow slot, `blend_bands` the second lookup in cascade
    bands, `cascade_output_slot` the map the cascade output shows, `render_passes` the defines of a
    render-pass draw."""
    extra = [("SUN_COUNT", str(suns)), ("LOCAL_LIGHT_COUNT", str(local)), *render_passes]
    extra += [{NORMALS_TARGET: "WRITE_NORMALS", LIGHT_TARGET: "WRITE_LIGHT", CASCADE_TARGET: "WRITE_CASCADE"}[target]
              for target in outputs]
    if CASCADE_TARGET in outputs:
        extra.append(("SHADOW_CASCADE_SLOT", str(cascade_output_slot)))
    filter_name = ""
    if shadows:
        extra += [("SHADOW_COUNT", str(shadows)), ("SHADOW_FILTER", str(shadow_filter))]
        filter_name = f",filter={shadow_filter}"
        if cascaded:
            extra.append(("SHADOW_CASCADED", str(cascaded)))
            filter_name += f",cascaded={cascaded}"
            if blend_bands:
                extra.append("SHADOW_BLEND_BANDS")  # the second lookup in the bands, only when there are bands
                filter_name += ",bands"
    named = [t if t != CASCADE_TARGET else f"{t}={cascade_output_slot}" for t in outputs]
    named += ["=".join(d) if isinstance(d, tuple) else d.lower() for d in render_passes]
    variant = f"{family.name}[suns={suns},local={local},shadows={shadows}{filter_name}{''.join(',' + t for t in named)}]"
    return variant, lambda: build_surface_shader(family.fragment, family.push_constants, (*family.defines, *extra))


def every_surface_variant(family: SurfaceFamily, light_counts, shadow_counts, shadow_filters) -> dict[str, callable]:
    """Variant name -> builder for the members of a surface family that cover every light count class,
    every shadow count with every filter, and every extra output, each against the others' extremes
    (for validating the GLSL on other compilers: the full product is thousands of shaders)."""
    output_sets = [(), (NORMALS_TARGET,), (LIGHT_TARGET,), (NORMALS_TARGET, LIGHT_TARGET)]
    combos = set()
    for suns in light_counts[0]:
        for local in light_counts[1]:
            combos.add((suns, local, 0, 0, ()))
            combos.add((suns, local, max(shadow_counts), shadow_filters[-1], output_sets[-1]))
    for shadows in shadow_counts:
        for shadow_filter in shadow_filters:
            combos.add((1, 1, shadows, shadow_filter, ()))
            combos.add((max(light_counts[0]), max(light_counts[1]), shadows, shadow_filter, output_sets[-1]))
    for outputs in output_sets:
        for shadows in (0, max(shadow_counts)):
            combos.add((1, 1, shadows, shadow_filters[0] if shadows else 0, outputs))
    combos = {combo + (0, False, -1) for combo in combos}
    for shadows in shadow_counts:  # cascaded sun maps: the first slot, or all; with and without bands
        if shadows:
            for cascaded in sorted({1, (1 << shadows) - 1}):
                for bands in (False, True):
                    for shadow_filter in shadow_filters:
                        combos.add((1, 1, shadows, shadow_filter, (), cascaded, bands, -1))
                    combos.add((max(light_counts[0]), max(light_counts[1]), shadows, shadow_filters[-1],
                                (*output_sets[-1], CASCADE_TARGET), cascaded, bands, 0))
    return dict(surface_variant_for(family, *combo) for combo in sorted(combos))


SURFACE_FAMILY = SurfaceFamily("lit", "lit_frag.glsl", (("INT", "shading_model"),))


def surface_pass(name: str, family: SurfaceFamily, objects, object_uniforms, snapshot, plan) -> RenderPass:
    """A pass drawing `objects`; it also writes the normals and light targets when a screen outline
    or the inspector needs them, and reads the frame's shadow maps when there are any."""
    variant = surface_variant(family, snapshot, plan)
    extra = extra_targets(snapshot, plan)
    plan.warnings.extend(missing_attribute_warnings(objects))
    reads = tuple(shadow_target(m) for m in plan.shadow_maps)
    return RenderPass(name, lambda ctx: draw_surfaces(ctx, variant, objects, object_uniforms, extra,
                                                      len(plan.shadow_maps), plan.outline_ids),
                      writes=(SCENE_COLOR, SCENE_DEPTH, *extra), reads=reads)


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


def passes(snapshot, plan, graph) -> list[RenderPass]:
    """One pass that draws every LIT/UNLIT object with faces; none when there is nothing to draw."""
    objects = [o for o in snapshot.objects if o.shading_model in SHADING_MODELS and o.entry.arrays.triangle_count]
    if not objects:
        return []
    return [surface_pass("lit_objects", SURFACE_FAMILY, objects, object_uniforms, snapshot, plan)]


def object_uniforms(shader, ob) -> None:
    shader.uniform_int("shading_model", SHADING_MODELS[ob.shading_model])


def draw_surfaces(ctx: FrameContext, variant: tuple, objects, object_uniforms, extra=(),
                  shadow_count: int = 0, outline_ids=None) -> None:
    """Draw the opaque, clipped and dithered materials of `objects` with a surface shader variant
    (name, builder), one draw per material; object_uniforms(shader, ob) sets what the shading model
    needs per object. Blended materials are drawn later, back to front (effects/blended)."""
    fb = framebuffer(ctx, (SCENE_COLOR, *extra), SCENE_DEPTH)
    with fb.bind():
        # LESS: where two surfaces' depths are equal in float32 (closer than it can tell apart), the first
        # drawn stays, as in Workbench (measured: benchmarks/workbench_depth.py)
        set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS", depth_write=True)
        shader = bind_surface_shader(ctx, variant, shadow_count)
        for ob in objects:
            draw_object(ctx, shader, ob, object_uniforms, extra, shadow_count, outline_ids, blended=False)


def bind_surface_shader(ctx: FrameContext, variant: tuple, shadow_count: int):
    """Bind a surface shader variant with the frame's uniform block and shadow maps."""
    shader = ctx.shaders.get(*variant)
    shader.bind()
    shader.uniform_block("frame", ctx.resources.frame_ubo)
    for slot, texture in enumerate(ctx.resources.shadow_textures[:shadow_count]):
        shader.uniform_sampler(f"shadow_map_{slot}", texture)
    return shader


def draw_object(ctx: FrameContext, shader, ob, object_uniforms, extra=(), shadow_count: int = 0,
                outline_ids=None, blended: bool = False) -> None:
    """Draw one object's batches whose materials are (or, blended=False, are not) Blended."""
    mesh_gpu = mesh_buffers(ctx.meshes, ob.entry, ob.name)
    shader.uniform_block("object_data", ctx.resources.object_ubos[ob.index])
    if shadow_count:
        shader.uniform_int("receive_shadows", int(ob.values.shadows.receive))
    object_uniforms(shader, ob)
    if NORMALS_TARGET in extra:
        shader.uniform_float("outline_id", float(outline_ids.get(ob.index, 0)))
    for material_index, batch in mesh_gpu.triangle_batches.items():
        look = ob.material(material_index)
        if look.blended != blended:
            continue
        if look.color_attribute is not None:
            batch = mesh_gpu.color_batch(ob.entry.arrays, material_index, look.color_attribute) or batch
        set_material_uniforms(shader, look, ctx.resources, batch is not mesh_gpu.triangle_batches[material_index])
        batch.draw(shader)
        ctx.count_draw(len(ob.entry.arrays.triangles_by_material[material_index]))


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
        light += n_dot_l[..., None] * np.asarray(sun.color, dtype=np.float64)
    specular = np.zeros_like(light)
    for local in local_lights:
        diffuse, highlight = local_light_reference(normals, positions, view_dirs, local)
        light += diffuse
        specular += highlight
    light = np.clip(light, 0.0, 1.0) if saturate else np.clip(light, 0.0, 1e30)
    color = light * np.asarray(base_rgb, dtype=np.float64) + specular
    return np.clip(color, 0.0, 1.0) if saturate else np.clip(color, 0.0, 1e30)
