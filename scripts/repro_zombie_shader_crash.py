"""Minimal reproducer (no add-on rendering: only its two-file point shader) of the segfault in GLBatch::draw on Mesa 22.3 llvmpipe.

    .venv/bin/python scripts/repro_zombie_shader_crash.py            # segfaults in F12 #2
    .venv/bin/python scripts/repro_zombie_shader_crash.py --safe     # B freed in its own context: fine
    .venv/bin/python scripts/repro_zombie_shader_crash.py --resync   # the add-on's fix: fine

In background mode an F12 render draws in the render's GPU context; Python's gpu calls after it run
in another (the draw manager's). Freeing a GPUShader while that other context is current leaves the
render context a "zombie" driver shader. Mesa 22.3 frees a context's zombies when the context is
released (`free_zombie_shaders`: `pipe->bind_vs_state(pipe, NULL)`, then delete), behind the back of
its state cache (`cso_context`): the driver has no vertex shader while the cache still holds the last
one drawn. The next draw there with that same shader skips the bind, and llvmpipe dereferences the
NULL vertex shader (`draw_find_shader_output`, swrast_dri.so +0x5d01da): SIGSEGV in GLBatch::draw.

Steps: F12 #1 compiles A and B in the render context and draws B, then A (the cache holds A);
Python drops B; F12 #2 draws A: the render context was released once as the render job started,
which freed B's zombie, so the draw crashes. --safe drops B inside F12 #2 instead (its own context
current: Mesa unbinds it through the cache). --resync runs shaderdemo_addon.draw.shader_bindings.
resync_shader_bindings() first in every render, as the add-on's frames do.
"""

import sys
from pathlib import Path

import bpy
import gpu

SAFE = "--safe" in sys.argv
RESYNC = "--resync" in sys.argv
sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from shaderdemo_addon.draw.shader_bindings import point_shader, resync_shader_bindings  # noqa: E402 (imported, not registered)
shaders: dict = {}
steps = []


def draw(shader) -> None:
    fmt = gpu.types.GPUVertFormat()
    fmt.attr_add(id="pos", comp_type="F32", len=2, fetch_mode="FLOAT")
    vbo = gpu.types.GPUVertBuf(fmt, 3)
    vbo.attr_fill("pos", ((-1.0, -1.0), (3.0, -1.0), (-1.0, 3.0)))
    batch = gpu.types.GPUBatch(type="TRIS", buf=vbo)
    target = gpu.types.GPUTexture((4, 4), format="RGBA16F")
    fb = gpu.types.GPUFrameBuffer(color_slots=(target,))
    with fb.bind():
        batch.draw(shader)


class ReproEngine(bpy.types.RenderEngine):
    bl_idname = "ZOMBIE_REPRO"
    bl_label = "Zombie shader repro"
    bl_use_gpu_context = True

    def render(self, depsgraph):
        if RESYNC:
            resync_shader_bindings()
        steps.pop(0)()


def f12_1():
    shaders["A"], shaders["B"] = point_shader(0.25), point_shader(0.75)
    draw(shaders["B"])
    draw(shaders["A"])


def f12_2():
    if SAFE:
        shaders.pop("B", None)
    draw(shaders["A"])


def f12(label: str) -> None:
    print(label, flush=True)
    bpy.ops.render.render()


bpy.utils.register_class(ReproEngine)
scene = bpy.context.scene
scene.render.engine = ReproEngine.bl_idname
scene.render.resolution_x = scene.render.resolution_y = 4
scene.render.resolution_percentage = 100
steps.extend([f12_1, f12_2, f12_2])
f12("F12 #1: compile A and B in the render context, draw B, then A")
if not SAFE:
    print("Python: drop B while the draw manager's context is current", flush=True)
    del shaders["B"]
f12("F12 #2: draw A")
f12("F12 #3: draw A")
print("survived", flush=True)
shaders.clear()
bpy.utils.unregister_class(ReproEngine)
