"""Live shader editing: the user shader folder, the per-frame change check and the viewport's
file watch.

The folder comes from the add-on preference *Shader Folder* (when Shader Demo is enabled as an
add-on or extension), else from the environment variable SHADERDEMO_SHADER_DIR (for `blender -b`
and scripts), else there is none and the packaged glsl/ files are used. Its files override the
packaged ones by name. Before each frame the shader cache stats the files its shaders were built
from (renders: every frame; the viewport: at most every CHECK_INTERVAL), and a timer that exists
only while a Shader Demo viewport shows Rendered shading redraws it when a file changes.
"""

from __future__ import annotations

import os
import shutil
import time
from pathlib import Path

import bpy

from . import ENGINE_ID
from ..render import renderer
from ..core import glsl_source
from ..draw import shaders

ENV_VAR = "SHADERDEMO_SHADER_DIR"
CHECK_INTERVAL = 0.25  # seconds between file checks in the viewport (and of the watch timer)
ADDON_ID = __package__.rpartition(".")[0]  # the package root: "shaderdemo_addon", or "bl_ext.<repo>.shaderdemo" as an extension


def configured_folder() -> tuple[str, str]:
    """(folder, where it was set: 'preferences' or ENV_VAR); ('', '') when none is set."""
    try:
        prefs = preferences()
    except AttributeError:  # no preferences (restricted context)
        prefs = None
    folder = getattr(prefs, "shader_dir", "") if prefs is not None else ""
    if folder:
        return os.path.expanduser(bpy.path.abspath(folder)), "preferences"
    folder = os.environ.get(ENV_VAR, "")
    if folder:
        return os.path.expanduser(folder), ENV_VAR
    return "", ""


def preferences():
    """The add-on's preferences, None when it is not enabled as an add-on (e.g. under the bpy module)."""
    addon = bpy.context.preferences.addons.get(ADDON_ID)
    return getattr(addon, "preferences", None) if addon is not None else None


def set_preference_folder(folder: str) -> bool:
    """Make `folder` the Shader Folder preference; False when there are no preferences to set."""
    prefs = preferences()
    if prefs is None:
        return False
    prefs.shader_dir = folder
    return True


def same_folder(a: str, b: str) -> bool:
    return os.path.normcase(os.path.abspath(a)) == os.path.normcase(os.path.abspath(b))


def apply_folder_setting() -> str | None:
    """Point the shader loader at the configured folder; a warning when it does not exist."""
    folder, source = configured_folder()
    if folder and not os.path.isdir(folder):
        glsl_source.set_user_folder(None)
        return f"shader folder '{folder}' ({source}) does not exist: drawing the add-on's shaders"
    glsl_source.set_user_folder(folder or None)
    return None


def begin_frame(cache: shaders.ShaderCache, interactive: bool) -> None:
    """Called once at the start of every frame: find changed shader files (the shaders built from
    them rebuild on use) and, in an interactive viewport redraw, keep the file watch alive."""
    note = apply_folder_setting()
    now = time.monotonic()
    if not interactive or now - cache.last_check >= CHECK_INTERVAL:
        cache.last_check = now
        cache.check_files()
    cache.begin_frame()
    if note:
        cache.frame_notes.append(note)
    if interactive:
        request_watch()


def reload_shaders() -> None:
    """Rebuild every shader from the current files on its next use (the next frame's stats list
    them in shaders_compiled), and redraw Shader Demo viewports."""
    renderer.get_renderer().shaders.reload_all()
    tag_viewports()


def copy_shaders(folder: str | os.PathLike, overwrite: bool = False) -> tuple[list[str], list[str]]:
    """Copy the packaged GLSL files into `folder` (created if needed) for editing; files already
    there are kept unless `overwrite`. Returns (copied, kept) file names."""
    target = Path(folder)
    target.mkdir(parents=True, exist_ok=True)
    copied, kept = [], []
    for _name, source in sorted(glsl_source.PACKAGED.items()):
        destination = target / source.name
        if destination.exists() and not overwrite:
            kept.append(source.name)
            continue
        shutil.copyfile(source, destination)
        copied.append(source.name)
    return copied, kept


# The watch: a timer that checks the files and redraws, alive only while a Shader Demo viewport
# shows Rendered shading (each such viewport frame starts it; it ends itself when none is left).

def request_watch() -> None:
    if not bpy.app.timers.is_registered(_watch_tick):
        bpy.app.timers.register(_watch_tick, first_interval=CHECK_INTERVAL, persistent=False)


def watch_running() -> bool:
    return bpy.app.timers.is_registered(_watch_tick)


def stop_watch() -> None:
    if bpy.app.timers.is_registered(_watch_tick):
        bpy.app.timers.unregister(_watch_tick)


def rendered_viewports() -> list:
    """The 3D view areas that show Shader Demo in Rendered shading."""
    wm = bpy.context.window_manager
    areas = []
    for window in (wm.windows if wm is not None else []):
        if window.scene.render.engine != ENGINE_ID:
            continue
        for area in window.screen.areas:
            if area.type == "VIEW_3D" and any(space.type == "VIEW_3D" and space.shading.type == "RENDERED"
                                              for space in area.spaces):
                areas.append(area)
    return areas


def tag_viewports() -> None:
    for area in rendered_viewports():
        area.tag_redraw()


def _watch_tick():
    areas = rendered_viewports()
    if not areas or renderer._renderer is None:
        return None  # unregisters the timer: no Shader Demo viewport is left
    cache = renderer._renderer.shaders
    apply_folder_setting()
    cache.last_check = time.monotonic()
    if cache.check_files():
        for area in areas:
            area.tag_redraw()
    return CHECK_INTERVAL


def register() -> None:
    pass  # nothing until a viewport asks (request_watch)


def unregister() -> None:
    stop_watch()
    glsl_source.set_user_folder(None)
