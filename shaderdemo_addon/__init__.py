"""Shader Demo: classic real-time shader effects drawn by our own GLSL through Blender's gpu module.

Public API (stable): `render_image`, `last_frame_stats`, `reload_shaders`, `register`, `unregister`.
"""

from __future__ import annotations

import atexit
import gc

from . import demos, engine, handlers, image_io, operators, properties, renderer, shader_reload, teapot, ui  # noqa: F401 (demos, image_io, teapot: API)
from .renderer import last_frame_stats, render_image
from .shader_reload import reload_shaders
from .snapshot import UserError

__all__ = ["render_image", "last_frame_stats", "reload_shaders", "register", "unregister", "UserError"]

# Registration order; unregister runs it backwards.
_MODULES = (properties, engine, operators, ui, handlers, shader_reload)
_registered = False


def register() -> None:
    """Register properties, the engine, operators, panels and handlers (a no-op when registered)."""
    global _registered
    if _registered:
        return
    for module in _MODULES:
        module.register()
    renderer.start()
    atexit.register(_free_gpu_at_exit)
    _registered = True


def unregister() -> None:
    """Remove everything register() added and free every GPU object and cache."""
    global _registered
    if not _registered:
        return
    renderer.stop()
    atexit.unregister(_free_gpu_at_exit)
    for module in reversed(_MODULES):
        module.unregister()
    _registered = False
    gc.collect()  # GPU objects are freed when their Python wrappers go


def _free_gpu_at_exit() -> None:
    """A script that exits without unregister(): free our GPU objects while the GPU context
    still exists (left to interpreter shutdown, they crash Blender's exit)."""
    renderer.stop()
    gc.collect()
