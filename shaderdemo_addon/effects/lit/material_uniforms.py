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


def set_material_uniforms(shader, look: MaterialLook, resources, has_attribute: bool = False) -> None:
    """Set one material's push constants and bind its image (a white texel when it has none or
    the image could not be loaded: its colour alone is used, with the renderer's warning);
    has_attribute: the batch drawn carries the colour attribute the material reads."""
    texture = resources.image_textures.get(look.image.name) if look.image is not None else None
    shader.uniform_float("base_color", look.base_color)
    shader.uniform_float("emission", (*look.emission, look.alpha_threshold))
    shader.uniform_int("material_mode", material_mode(look, texture is not None, has_attribute))
    shader.uniform_sampler("base_texture", texture if texture is not None else resources.white_texture)
