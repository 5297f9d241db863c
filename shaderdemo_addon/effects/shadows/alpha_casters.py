"""Alpha in the shadow pass: a material whose alpha can be below 1 casts through it when its Transparent
Shadows is on (EEVEE 4.2+: `use_transparent_shadow`, whatever its Render Method): Alpha Clip casts its
holes at the clip threshold, Dithered and Blended a dithered cut whose threshold turns every render
sample, so a frame of several samples draws the map again each sample and their shadows average to the
alpha (EEVEE's is dithered too). Only those materials' batches are drawn with the UVs and the image
(shadow_depth_alpha_*.glsl); every other caster keeps the depth-only shader. With Transparent Shadows
off the whole surface casts, as in EEVEE."""

from __future__ import annotations

import gpu

from ...draw.frame_data import object_vertex_glsl, scene_shader_info
from ...core.glsl_source import load_glsl
from ..sampling import sample_turn


def build_shader() -> gpu.types.GPUShaderCreateInfo:
    interface = gpu.types.GPUStageInterfaceInfo("shadow_alpha_interface")
    interface.smooth("VEC2", "v_uv")
    info = scene_shader_info(frame=False)
    info.push_constant("MAT4", "light_view_projection")
    info.push_constant("VEC4", "base_color")  # material_uniforms.py, as the surface's
    info.push_constant("VEC4", "emission")  # w: the alpha clip threshold
    info.push_constant("INT", "material_mode")
    info.push_constant("FLOAT", "alpha_seed")  # the dither's turn this sample
    info.sampler(0, "FLOAT_2D", "base_texture")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(2, "VEC2", "uv")
    info.vertex_out(interface)
    info.vertex_source(object_vertex_glsl("shadow_depth_alpha_vert.glsl"))
    info.fragment_source(load_glsl("shadow_depth_alpha_frag.glsl"))
    return info


def casts_alpha(look) -> bool:
    """Whether a material's shadow goes through its alpha (else the whole surface casts)."""
    return bool(look.drawn and look.transparent_shadow and look.blend != "OPAQUE"
                and (look.base_color[3] < 1.0 or look.alpha_from_image))


def dithered(look) -> bool:
    """A caster whose shadow is a dithered cut (drawn again each sample of a frame of several)."""
    return casts_alpha(look) and look.blend != "CLIP"


def key(look) -> tuple:
    """What of a material its shadow depends on (the map's content key)."""
    if not casts_alpha(look):
        return ()
    return (look.blend, look.base_color[3], look.alpha_threshold, look.alpha_from_image,
            look.image.name if look.image is not None else "", look.extension, look.closest)


def bind(ctx, look, light_view_projection, sample: int):
    """Bind the alpha caster shader for `look` (its alpha, image and this sample's dither); returns it."""
    from ..lit.material_uniforms import set_material_uniforms  # lit imports this effect

    shader = ctx.shaders.get("shadow_depth_alpha")
    shader.bind()
    shader.uniform_float("light_view_projection", light_view_projection)
    set_material_uniforms(shader, look, ctx.resources)
    shader.uniform_float("alpha_seed", sample_turn(sample))
    return shader
