"""A material's look (scene/materials.py) as the surface shaders' inputs: `base_color`, `emission`
(w: the alpha clip threshold) and `material_mode`, whose bits glsl/lib/material_texture.glsl reads (for the
surfaces and the shadow casters with alpha)."""

from __future__ import annotations

from ...scene.materials import BLEND_MODES, EXTENSIONS, MaterialLook

COLOR_CONSTANT, COLOR_IMAGE, COLOR_ATTRIBUTE = 0, 1, 2  # GLSL: MATERIAL_COLOR_CONSTANT, _IMAGE, _ATTRIBUTE


def material_mode(look: MaterialLook, has_image: bool, has_attribute: bool = False) -> int:
    """bits 0-1 the colour source, 2-3 the extension, 4 closest, 5 alpha from the image, 6-7 the
    alpha mode (scene/materials.py BLEND_MODES order), 8 and up the material's pass index (IndexMA)."""
    color = COLOR_IMAGE if has_image and look.image_color else COLOR_ATTRIBUTE if has_attribute else COLOR_CONSTANT
    mode = color | (EXTENSIONS.index(look.extension) if look.extension in EXTENSIONS else 0) << 2
    mode |= int(look.closest) << 4
    mode |= int(has_image and look.alpha_from_image) << 5
    return mode | BLEND_MODES.index(look.blend) << 6 | max(int(look.pass_index), 0) << 8


# bsdf_params, bsdf_tint of a material without a Principled BSDF in a Principled variant: F0 0, no glass (its
# diffuse alone, as the Lambert draws it; the light's add-on Blinn-Phong highlight is not drawn, warned)
LAMBERT = ((0.0, 1.0, 0.0, 1.0), (1.0, 1.0, 1.0, 0.0))


def set_material_uniforms(shader, look: MaterialLook, resources, has_attribute: bool = False) -> None:
    """Set one material's push constants and bind its image (a white texel when it has none or
    the image could not be loaded: its colour alone is used, with the renderer's warning);
    has_attribute: the batch drawn carries the colour attribute the material reads."""
    texture = resources.image_textures.get(look.image.name) if look.image is not None else None
    set_if_read(shader.uniform_float, "base_color", look.base_color)
    set_if_read(shader.uniform_float, "emission", (*look.emission, look.alpha_threshold))
    set_if_read(shader.uniform_int, "material_mode", material_mode(look, texture is not None, has_attribute))
    shader.uniform_sampler("base_texture", texture if texture is not None else resources.white_texture)


def set_if_read(setter, name: str, value) -> bool:
    """Set a push constant the shader reads (True), else nothing (False): a variant without the alpha test
    (surface_variants.py), a draw whose outputs need no normal, or a body edited by the user, may not read
    one, the compiler drops it, and setting it would raise."""
    try:
        setter(name, value)
    except ValueError:
        return False
    return True


def set_principled_inputs(shader, look: MaterialLook, _resources) -> None:
    """The Principled inputs (principled_lib.glsl) of one material in a Principled variant: its own, or
    LAMBERT for a material without a Principled BSDF."""
    params, tint = look.bsdf.packed() if look.bsdf is not None else LAMBERT
    set_if_read(shader.uniform_float, "bsdf_params", params)
    set_if_read(shader.uniform_float, "bsdf_tint", tint)
