"""Render passes for the compositor (F12): what the view layer asks for besides Combined
(scene/render_passes.py), drawn into targets of their own only when asked, and listed in the plan
(plan.pass_outputs) for render/sampling.py to accumulate and blender/engine.py to write.

- From the scene's depth, one full-screen pass (render_pass_depth_frag.glsl): Depth (Z, 1e10 where
  nothing was drawn), Position (world), Mist (the World's Mist settings) and Env (the World where
  nothing was drawn).
- From the surfaces, one more draw of the lit and cel objects' opaque materials after every opaque
  surface, depth-tested against the scene's depth without writing it, by their own shading (lit or
  cel) compiled to write passes instead of colour (surface_lib.glsl: write_render_passes): Normal
  (world), IndexOB and IndexMA (pass_index), Emit, Shadow (the lights' diffuse with their shadows
  over without), Cel Band (1 the brightest band; 0 not cel), a Shadow_<light> per shadow map,
  and a Combined_<group> per light group (the shaded colour times the group's share of the light,
  the World's group with the background: the groups add up to the surfaces' colour). At most 6
  outputs a draw (the gpu module's framebuffer limit); more take another draw. What a draw does not
  write the compiler leaves out (the per-object values it reads are in the object block, not uniforms a
  draw must find), so the indices or normals alone do not pay for the shading.
- Depth, Position and the indices are the first sample's (not averaged across edges, as Cycles'),
  the others the mean of the samples as Combined is (draw/pass_outputs.py).
- The Outline and Pre-Blur passes are the outline's and the blur's (effects/outline, edge_outline, blur).
"""

from __future__ import annotations

import numpy as np

from ...core.glsl_source import load_glsl
from ...draw.frame_data import uniform_buffer
from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass, TargetSpec, framebuffer, set_pass_state
from ...draw.fullscreen import draw_fullscreen_into, fullscreen_shader_info
from ...draw.pass_outputs import AVERAGE, FIRST, PassOutput
from ...draw.depth_reconstruction import bind_depth, depth_block
from ...scene.render_passes import LIGHT_GROUP_PREFIX, SHADOW_FACTOR_PREFIX
from ..lit.surface_variants import PassWrites, ShadowKey, SurfaceVariant
from ..blended import draw_groups, object_variants, surface_families, surface_groups
from ..shadows import shadow_target

DEPTH_POSITION, MIST_ENVIRONMENT = "pass_depth_position", "pass_mist_environment"
# A surface output: its name (surface_lib.glsl writes out_pass_<name> under WRITE_PASS_<NAME>), its target, its passes
# (name, components) and how they take the samples.
SURFACE_OUTPUTS = (
    ("NORMAL", "pass_normal", (("Normal", (0, 1, 2)),), AVERAGE),
    ("IDS", "pass_ids", (("IndexOB", (0,)), ("IndexMA", (1,)), ("Cel Band", (2,))), FIRST),
    ("EMISSION", "pass_emission", (("Emit", (0, 1, 2)),), AVERAGE),
    ("SHADOW", "pass_shadow", (("Shadow", (0, 1, 2)),), AVERAGE),
)
SHADOW_MAPS = "pass_shadow_maps"  # a shadow map's factor in the component of its slot
SHADOW_MAP_COMPONENTS = 4  # the first four maps' factors (surface_lib.glsl: out_pass_shadow_maps)
MAX_OUTPUTS = 6  # colour attachments a framebuffer of the gpu module takes
FALLOFF_EXPONENTS = {"QUADRATIC": 2.0, "LINEAR": 1.0, "INVERSE_QUADRATIC": 0.5}

TARGETS = {
    DEPTH_POSITION: TargetSpec("RGBA32F", clear=False),
    MIST_ENVIRONMENT: TargetSpec("RGBA32F", clear=False),
    "pass_normal": TargetSpec("RGBA32F"),
    "pass_ids": TargetSpec("RGBA32F"),
    "pass_emission": TargetSpec("RGBA16F"),
    "pass_shadow": TargetSpec("RGBA16F"),
    SHADOW_MAPS: TargetSpec("RGBA16F"),
}
DEPTH_PASSES = {"Depth": (DEPTH_POSITION, (3,), FIRST), "Position": (DEPTH_POSITION, (0, 1, 2), FIRST),
                "Mist": (MIST_ENVIRONMENT, (3,), AVERAGE), "Env": (MIST_ENVIRONMENT, (0, 1, 2), AVERAGE)}
SHADERS = {"render_pass_depth": lambda: fullscreen_shader_info(
    "render_pass_depth_frag.glsl", ("depth_texture",),
    uniform_blocks=((load_glsl("render_pass_data.glsl"), "DepthPassData", "pass_data"), depth_block()),
    outputs=("out_depth_position", "out_mist_environment"))}


def group_target(index: int) -> str:
    return f"pass_group_{index}"


def plan(snapshot, frame_plan, _cache) -> None:
    """The light groups' and shadow maps' passes join the asked names (the inspector adds its own);
    what the view layer asks that nobody makes is said once."""
    request = snapshot.values.passes
    if snapshot.values.purpose == "RENDER":
        frame_plan.render_passes.update(LIGHT_GROUP_PREFIX + group for group in request.light_groups)
    if request.shadow_factors:
        frame_plan.render_passes.update(SHADOW_FACTOR_PREFIX + m.source.name for m in frame_plan.shadow_maps)
    if request.unsupported:
        frame_plan.warnings.append(f"render passes Shader Demo does not make (left out of the Render Result): "
                                   f"{', '.join(request.unsupported)}")


def passes(snapshot, plan, graph) -> list[RenderPass]:
    asked = plan.render_passes
    out = []
    depth = [name for name in DEPTH_PASSES if name in asked]
    if depth:
        for name in depth:
            target, components, samples = DEPTH_PASSES[name]
            plan.pass_outputs.append(PassOutput(name, target, components, samples))
        out.append(RenderPass("render_pass_depth", lambda ctx: draw_depth_passes(ctx, snapshot.values.passes.mist),
                              writes=(DEPTH_POSITION, MIST_ENVIRONMENT), reads=(SCENE_DEPTH,)))
    outputs = _surface_outputs(snapshot, plan, graph, asked)
    objects = [o for o in snapshot.objects if o.shading_model in surface_families() and o.entry.arrays.triangle_count]
    if outputs and objects:
        for number, start in enumerate(range(0, len(outputs), MAX_OUTPUTS)):
            chunk = outputs[start:start + MAX_OUTPUTS]
            out.append(_surface_pass(f"render_pass_surfaces{'_' + str(number + 1) if number else ''}", chunk,
                                     objects, snapshot, plan))
    elif outputs:  # nothing to draw: the targets hold what they were cleared to (the background's)
        out.append(RenderPass("render_pass_surfaces", lambda ctx: None, writes=tuple(o[1] for o in outputs)))
    return out


def _surface_outputs(snapshot, plan, graph, asked) -> list[tuple]:
    """The surface draws' outputs this frame, in order: (output, target), an output a WRITE_PASS_ name or
    ("LIGHT_GROUP", index); their passes are added to
    plan.pass_outputs, the light groups' targets declared."""
    outputs = []
    for output, target, names, samples in SURFACE_OUTPUTS:
        made = [(name, components) for name, components in names if name in asked]
        if made:
            outputs.append((output, target))
            plan.pass_outputs.extend(PassOutput(name, target, components, samples) for name, components in made)
    maps = [m for m in plan.shadow_maps if SHADOW_FACTOR_PREFIX + m.source.name in asked]
    plan.warnings.extend(f"render pass '{SHADOW_FACTOR_PREFIX + m.source.name}' is not written: only the first "
                         f"{SHADOW_MAP_COMPONENTS} shadow maps have a factor pass" for m in maps
                         if m.slot >= SHADOW_MAP_COMPONENTS)
    maps = [m for m in maps if m.slot < SHADOW_MAP_COMPONENTS]
    if maps:
        outputs.append(("SHADOW_MAPS", SHADOW_MAPS))
        plan.pass_outputs.extend(PassOutput(SHADOW_FACTOR_PREFIX + m.source.name, SHADOW_MAPS, (m.slot,)) for m in maps)
    world_group = snapshot.values.world_light_group
    for index, group in enumerate(snapshot.values.passes.light_groups):
        if LIGHT_GROUP_PREFIX + group not in asked:
            continue
        graph.declare(group_target(index), TargetSpec("RGBA32F", background=group == world_group))
        outputs.append((("LIGHT_GROUP", index), group_target(index)))
        plan.pass_outputs.append(PassOutput(LIGHT_GROUP_PREFIX + group, group_target(index), (0, 1, 2)))
    return outputs


def _chunk_writes(chunk) -> PassWrites:
    """What one surface draw writes: its passes in order, then its run of light groups."""
    groups = [output[1] for output, _ in chunk if isinstance(output, tuple)]
    return PassWrites(tuple(output for output, _ in chunk if isinstance(output, str)),
                      groups[0] if groups else 0, len(groups))


def every_pass_variant(family, suns: int, local: int, shadows: int, shadow_filter: int) -> dict:
    """Variant name -> builder of a surface family's render-pass draws: each output alone, every output
    with light groups, a draw of MAX_OUTPUTS light groups (render/shader_variants.py: the GLSL validation)."""
    surface = [(output, target) for output, target, _, _ in SURFACE_OUTPUTS] + [("SHADOW_MAPS", SHADOW_MAPS)]
    chunks = [[output] for output in surface] + [[(("LIGHT_GROUP", 0), "g")]]
    chunks += [surface + [(("LIGHT_GROUP", k), "g") for k in range(MAX_OUTPUTS - len(surface))],
               [(("LIGHT_GROUP", k), "g") for k in range(3, 3 + MAX_OUTPUTS)]]
    shadow_key = ShadowKey(shadows, shadow_filter)
    variants = [SurfaceVariant(family, suns, local, shadow_key, render_passes=_chunk_writes(c)) for c in chunks]
    return {variant.name: variant.build for variant in variants}


def _surface_pass(name: str, chunk, objects, snapshot, plan) -> RenderPass:
    """One draw of `objects` writing `chunk`'s outputs (light groups last, consecutive: the shader
    writes out_group_0.. for LIGHT_GROUP_FIRST..)."""
    targets = tuple(target for _, target in chunk)
    groups = surface_groups(object_variants(snapshot, plan, objects, _chunk_writes(chunk)), objects)

    def draw(ctx: FrameContext) -> None:
        fb = framebuffer(ctx, targets, SCENE_DEPTH)
        with fb.bind():
            # the surfaces drawn already wrote the depth: only what is in front is written
            set_pass_state(fb, ctx.width, ctx.height, depth_test="LESS_EQUAL", depth_write=False)
            draw_groups(ctx, groups)

    reads = (SCENE_DEPTH, *(shadow_target(m) for m in plan.shadow_maps))
    return RenderPass(name, draw, writes=targets, reads=reads)


def depth_pass_block(camera, mist: tuple, environment) -> bytes:
    """DepthPassData (render_pass_data.glsl) bytes."""
    data = np.zeros(8, np.float32)
    data[0:4] = [mist[0], mist[1], FALLOFF_EXPONENTS.get(mist[2], 2.0), 0.0 if camera.is_orthographic else 1.0]
    data[4:8] = [*environment[:3], 1.0]
    return data.tobytes()


def draw_depth_passes(ctx: FrameContext, mist: tuple) -> None:
    block = uniform_buffer(depth_pass_block(ctx.snapshot.camera, mist, ctx.snapshot.values.environment))

    def bind(shader):
        shader.uniform_sampler("depth_texture", ctx.textures[SCENE_DEPTH])
        shader.uniform_block("pass_data", block)
        return block, bind_depth(shader, ctx)  # this sample's projection: what the depth was drawn with

    fb = framebuffer(ctx, (DEPTH_POSITION, MIST_ENVIRONMENT))
    draw_fullscreen_into(fb, ctx.textures[DEPTH_POSITION], ctx.shaders.get("render_pass_depth"),
                         ctx.resources.fullscreen_batch, bind)
    ctx.count_draw(1)
