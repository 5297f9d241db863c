"""Shader Demo: classic real-time shader effects drawn by our own GLSL through Blender's gpu module.

Public API (stable): `render_image`, `last_frame_stats`, `reload_shaders`, `register`, `unregister`.
"""

from __future__ import annotations

import atexit
import gc

from .blender import demos, engine, handlers, image_io, operators, properties, ui, versioning  # noqa: F401 (demos, image_io: API)
from .blender import shader_reload
from .render import renderer
from .scene import teapot  # noqa: F401 (API)
from .blender.render_api import render_image
from .render.renderer import last_frame_stats
from .blender.shader_reload import reload_shaders
from .scene.boundary import UserError

__all__ = ["render_image", "last_frame_stats", "reload_shaders", "register", "unregister", "UserError",
           "AlreadyRegistered"]

# Registration order; unregister runs it backwards.
_MODULES = (properties, versioning, engine, operators, ui, handlers, shader_reload)
_registered = False


class AlreadyRegistered(RuntimeError):
    """Another copy of Shader Demo (the installed extension, or the repository package) is registered."""


def registered_copy() -> str | None:
    """The package of another registered copy of Shader Demo, or None: one that owns the SHADERDEMO
    render engine or the `Scene.shaderdemo` settings (two copies would replace each other's classes,
    and unregistering one would break the other)."""
    import bpy

    ours = __name__ + "."
    for base, name in ((bpy.types.RenderEngine, "bl_idname"), (bpy.types.PropertyGroup, "__name__")):
        for cls in base.__subclasses__():
            wanted = "SHADERDEMO" if name == "bl_idname" else "ShaderDemoSceneSettings"
            if getattr(cls, name, None) == wanted and cls.is_registered and not cls.__module__.startswith(ours):
                return cls.__module__.rsplit(".", 2)[0]  # <package>.blender.<module>
    if "shaderdemo" in bpy.types.Scene.bl_rna.properties:
        return "another add-on (it defines bpy.types.Scene.shaderdemo)"
    return None


def register() -> None:
    """Register properties, the engine, operators, panels and handlers (a no-op when registered).

    Refuses (AlreadyRegistered, naming both) while another copy of the add-on is registered, and
    leaves that copy as it was."""
    global _registered
    if _registered:
        return
    other = registered_copy()
    if other is not None:
        raise AlreadyRegistered(
            f"Shader Demo is already registered from '{other}', so this copy ('{__name__}') was not registered. "
            f"Disable that one first (Edit > Preferences > Add-ons, or bpy.ops.preferences.addon_disable(module="
            f"'{other}') for the installed extension), then register this one; see docs/manual.md, 'Developing "
            f"with the extension installed'.")
    for module in _MODULES:
        module.register()
    renderer.start(begin_frame=shader_reload.begin_frame)
    atexit.register(_unregister_at_exit)
    _registered = True


def unregister() -> None:
    """Remove everything register() added and free every GPU object and cache."""
    global _registered
    if not _registered:
        return
    renderer.stop()
    atexit.unregister(_unregister_at_exit)
    for module in reversed(_MODULES):
        module.unregister()
    _registered = False
    gc.collect()  # GPU objects are freed when their Python wrappers go


def _unregister_at_exit() -> None:
    """A script that exits without unregister(): unregister here, while Blender is still whole.

    Left registered, our classes, handlers and timers keep Python functions alive from C, and
    through their globals the `bpy` module. On Blender 4.2 and 4.5 (the `bpy` module builds)
    Blender shuts itself down only when the `bpy` module object is freed, so it never does:
    4.2 then segfaults in C++ static destructors that free Python classes after the
    interpreter is gone, 4.5 reports `Not freed memory blocks` and hangs (docs/testing.md).
    Blender 5.0 detects exit another way, but freeing our GPU objects while the GPU context
    exists is right on every version."""
    unregister()
