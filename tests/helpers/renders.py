"""Rendering through Blender's F12 operator and reading what it wrote back, and a fresh shader cache."""

from __future__ import annotations

import bpy
import numpy as np


def render_to_exr(scene, path, as_active: bool = False) -> np.ndarray:
    """F12 through Blender's operator, written as 32-bit EXR and read back, row 0 at the top.
    Like a script, with the operator's scene= (which renders the active scene's frame), or
    `as_active`: with `scene` as the context scene, as the user's F12 of the scene on screen."""
    scene.render.filepath = str(path)
    settings = scene.render.image_settings
    settings.file_format, settings.color_depth, settings.color_mode = "OPEN_EXR", "32", "RGBA"
    settings.exr_codec = "ZIP"  # Blender's default (a scene made by bpy.data.scenes.new starts at NONE)
    if as_active:
        with bpy.context.temp_override(scene=scene, view_layer=scene.view_layers[0]):
            bpy.ops.render.render(write_still=True)
    else:
        bpy.ops.render.render(write_still=True, scene=scene.name)
    return load_exr(path)


def load_exr(path) -> np.ndarray:
    image = bpy.data.images.load(str(path))
    try:
        width, height = image.size
        pixels = np.empty(width * height * 4, np.float32)
        image.pixels.foreach_get(pixels)
    finally:
        bpy.data.images.remove(image)
    return pixels.reshape(height, width, 4)[::-1]


def multilayer_exr(scene, path) -> None:
    """F12 output as a 32-bit multilayer EXR at Blender's default codec, ZIP (the startup file's; a scene
    made by bpy.data.scenes.new starts at NONE), read by tests/helpers/exr.py (5.0: a media type; before: a file format)."""
    settings = scene.render.image_settings
    if hasattr(settings, "media_type"):
        settings.media_type = "MULTI_LAYER_IMAGE"
    else:
        settings.file_format = "OPEN_EXR_MULTILAYER"
    settings.color_depth, settings.exr_codec = "32", "ZIP"
    scene.render.filepath = str(path)


def f12(scene, view_layer, **kwargs) -> None:
    """bpy.ops.render.render(**kwargs) with `scene` and `view_layer` as the context's (the user's F12)."""
    with bpy.context.temp_override(scene=scene, view_layer=view_layer):
        bpy.ops.render.render(**kwargs)


def fresh_shader_cache():
    """Drop every compiled shader (the renderer's ShaderCache, emptied): the next frame compiles what it
    draws, and has no last good build to fall back on. Returns the cache. As a fixture: fresh_shaders."""
    from shaderdemo_addon.render.renderer import get_renderer

    cache = get_renderer().shaders
    cache.clear()
    return cache
