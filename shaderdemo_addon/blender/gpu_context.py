"""A GPU context for `gpu` calls outside a render (scripts under `bpy`, tests).

In background mode the gpu module is unavailable until a GPU context exists. One
tiny render with our engine (bl_use_gpu_context = True) creates it for the rest of
the process (measured: 0.07 s), see docs/architecture.md (GPU contexts).
"""

from __future__ import annotations

import bpy
import gpu

from . import ENGINE_ID

_ready = False
bootstrapping = False  # read by the engine: render nothing during the bootstrap render


def ensure() -> None:
    global _ready, bootstrapping
    if not bpy.app.background or (_ready and _context_active()):
        _ready = True
        return
    scene = bpy.data.scenes.new(".shaderdemo_gpu_context")
    camera_data = bpy.data.cameras.new(".shaderdemo_gpu_context")
    camera = bpy.data.objects.new(".shaderdemo_gpu_context", camera_data)
    try:
        scene.collection.objects.link(camera)
        scene.camera = camera
        scene.render.engine = ENGINE_ID
        scene.render.resolution_x = scene.render.resolution_y = 4
        scene.render.resolution_percentage = 100
        bootstrapping = True
        bpy.ops.render.render(scene=scene.name)
    finally:
        bootstrapping = False
        bpy.data.objects.remove(camera)
        bpy.data.cameras.remove(camera_data)
        bpy.data.scenes.remove(scene)
    _ready = True


def _context_active() -> bool:
    """Whether Python's gpu calls have a context now. Blender 4.5 drops it after a render job
    that renders a second scene (a compositor Render Layers node of another scene); a
    GPUUniformBuf raises then (most other gpu calls crash), and one bootstrap render restores it."""
    try:
        gpu.types.GPUUniformBuf(gpu.types.Buffer("UBYTE", 16, bytes(16)))
    except (RuntimeError, SystemError):
        return False
    return True


def mark_ready() -> None:
    """Any render of our engine leaves a usable context behind."""
    global _ready
    _ready = True
