"""Depsgraph, undo and file-load handlers that keep the mesh cache honest."""

from __future__ import annotations

import bpy
from bpy.app.handlers import persistent

from . import renderer


@persistent
def on_depsgraph_update(scene, depsgraph) -> None:
    """Bump the geometry generation of every object or mesh whose geometry changed."""
    active = renderer._renderer
    if active is None or depsgraph is None:
        return
    for update in depsgraph.updates:
        if update.is_updated_geometry and update.id is not None:
            active.meshes.mark_geometry_changed(update.id.original.session_uid)


@persistent
def on_data_replaced(*_args) -> None:
    """Undo and file loads replace data wholesale: forget every cached mesh."""
    if renderer._renderer is not None:
        renderer._renderer.meshes.clear()


_HANDLERS = (
    (bpy.app.handlers.depsgraph_update_post, on_depsgraph_update),
    (bpy.app.handlers.frame_change_post, on_depsgraph_update),
    (bpy.app.handlers.undo_post, on_data_replaced),
    (bpy.app.handlers.redo_post, on_data_replaced),
    (bpy.app.handlers.load_post, on_data_replaced),
)


def register() -> None:
    for handler_list, function in _HANDLERS:
        if function not in handler_list:
            handler_list.append(function)


def unregister() -> None:
    for handler_list, function in _HANDLERS:
        while function in handler_list:
            handler_list.remove(function)
