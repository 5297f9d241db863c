"""Depsgraph, frame-change, render-job, undo and file-load handlers that keep the caches honest.

What Blender reports, and what it means for cached meshes (mesh_cache.py):
- depsgraph_update_post: geometry *edits* (the view layer's depsgraph is evaluated before
  every F12 too, so a script's edits are seen before a background render).
- frame_change_post of an existing depsgraph (a viewport frame change, frames 2+ of an
  animation render): the IDs whose geometry changes with time.
- The first frame_change_post of a render job comes from a depsgraph built for that render,
  which reports every ID as updated: it says nothing about what changed, and is ignored.
- A script may edit a scene that is not the active one, whose view-layer depsgraph nobody
  evaluates, and then render it: a render started on the main thread (scripts, `blender -b`)
  first brings that depsgraph up to date, so the edits are reported before the render.
  (A render job started from the UI runs on its own thread; there the edited scene is the
  one on screen, evaluated by Blender after every edit.)
- Undo, redo and file loads replace data wholesale: every cache is dropped.
- A loaded file's demo scenes saved before the Light Units setting get the Original units.
"""

from __future__ import annotations

import threading

import bpy
from bpy.app.handlers import persistent

from . import render_api
from ..render import renderer
from .demos import DEMO_KEY
from ..scene.light_units import ORIGINAL

_fresh_render_depsgraph = False  # a render job began: its first frame change is a new depsgraph


def _geometry_updates(depsgraph) -> list[int]:
    return [u.id.original.session_uid for u in depsgraph.updates if u.is_updated_geometry and u.id is not None]


@persistent
def on_depsgraph_update(scene, depsgraph) -> None:
    active = renderer._renderer
    if active is None or depsgraph is None:
        return
    active.scene_updates += 1  # any edit: the viewport's accumulated samples start again
    for uid in _geometry_updates(depsgraph):
        active.meshes.mark_edited(uid)
    images = [u.id.name for u in depsgraph.updates if isinstance(u.id, bpy.types.Image)]
    if images and "world" in active.effect_caches:  # a repainted or reloaded image: its World maps go
        active.effect_caches["world"].image_changed(images)


@persistent
def on_frame_change(scene, depsgraph) -> None:
    global _fresh_render_depsgraph
    active = renderer._renderer
    if active is None or depsgraph is None:
        return
    if depsgraph.mode == "RENDER" and _fresh_render_depsgraph:
        _fresh_render_depsgraph = False
        return
    active.meshes.frame_changed(scene.original.session_uid, _geometry_updates(depsgraph))


@persistent
def on_render_init(scene, *_args) -> None:
    global _fresh_render_depsgraph
    _fresh_render_depsgraph = True
    active = renderer._renderer
    if active is not None and len(active.meshes) and threading.current_thread() is threading.main_thread():
        render_api.evaluated_depsgraph(scene)  # reports the scene's edits (on_depsgraph_update)


@persistent
def on_render_end(*_args) -> None:
    global _fresh_render_depsgraph
    _fresh_render_depsgraph = False


@persistent
def on_data_replaced(*_args) -> None:
    if renderer._renderer is not None:
        renderer._renderer.forget_scene_data()


@persistent
def on_load(*_args) -> None:
    """A demo scene saved before Light Units existed was built for the Original units: say so in its
    settings (the renderer reads it that way regardless; this makes the panel show it)."""
    for scene in bpy.data.scenes:
        if scene.get(DEMO_KEY) is not None and scene.shaderdemo.get("light_units") is None:
            scene.shaderdemo.light_units = ORIGINAL


_HANDLERS = (
    (bpy.app.handlers.depsgraph_update_post, on_depsgraph_update),
    (bpy.app.handlers.frame_change_post, on_frame_change),
    (bpy.app.handlers.render_init, on_render_init),
    (bpy.app.handlers.render_complete, on_render_end),
    (bpy.app.handlers.render_cancel, on_render_end),
    (bpy.app.handlers.undo_post, on_data_replaced),
    (bpy.app.handlers.redo_post, on_data_replaced),
    (bpy.app.handlers.load_post, on_data_replaced),
    (bpy.app.handlers.load_post, on_load),
)


def register() -> None:
    for handler_list, function in _HANDLERS:
        if function not in handler_list:
            handler_list.append(function)


def unregister() -> None:
    for handler_list, function in _HANDLERS:
        while function in handler_list:
            handler_list.remove(function)
