"""Shaders freed in one GPU context while another drew with them (README: How it works, GPU contexts).

Each case runs Blender in a process of its own: without the fix it segfaults (Mesa 22.3 llvmpipe),
which must not take the suite with it.
"""

from __future__ import annotations

import os
import subprocess
import sys
from helpers.paths import REPO


# F12 of a cel scene and of a plain one (the render context's state cache then holds the lit
# shader); a GLSL edit rebuilds the cel shader in a viewport-path frame (Python's context), which
# frees the F12-context copy of the old one as a zombie; the next F12 of the plain scene draws the
# lit shader first. Without the resync this segfaulted in GLBatch::draw, every time.
REBUILT_IN_THE_OTHER_CONTEXT = r"""
import os, sys
sys.path.insert(0, sys.argv[1])
import bpy
import numpy as np
import shaderdemo_addon as sd
from shaderdemo_addon import demos
from shaderdemo_addon.blender import shader_reload

folder = os.environ["SHADERDEMO_SHADER_DIR"]
shader_reload.copy_shaders(folder)


def scene_with(name, model):
    scene = bpy.data.scenes.new(name)
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x = scene.render.resolution_y = 32
    scene.render.resolution_percentage = 100
    demos.add_camera(scene, (0.0, -6.0, 4.0))
    demos.add_sun(scene, "Sun", (1.0, 1.0, 1.0), (0.3, -0.2, 1.0), 1.0)
    demos.add_cube(scene, "Cube").shaderdemo.shading_model = model
    return scene


sd.register()
sd.blender.gpu_context.ensure()
plain, cel = scene_with("plain", "LIT"), scene_with("cel", "CEL")
sd.render_image(cel)
first = sd.render_image(plain)
assert sd.last_frame_stats()["passes"] == ["lit_objects"], sd.last_frame_stats()["passes"]
with open(os.path.join(folder, "cel_frag.glsl"), "a") as file:
    file.write("\n// edited\n")
sd.render_image(cel, viewport=True)
assert sd.last_frame_stats()["shaders_reloaded"] == ["cel[suns=1,local=0,shadows=0]"], sd.last_frame_stats()
again = sd.render_image(plain)
assert sd.last_frame_stats()["shaders_compiled"] == [], sd.last_frame_stats()["shaders_compiled"]
assert np.array_equal(first, again) and np.isfinite(again).all()
sd.unregister()
print("SURVIVED")
"""


def run_child(args, env=None) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, *args], env=env, capture_output=True, text=True, timeout=300,
                          cwd=str(REPO))


def test_f12_after_a_shader_was_rebuilt_in_the_viewport_context(tmp_path):
    env = dict(os.environ, SHADERDEMO_SHADER_DIR=str(tmp_path))
    result = run_child(["-c", REBUILT_IN_THE_OTHER_CONTEXT, str(REPO)], env)
    assert result.returncode == 0 and "SURVIVED" in result.stdout, (result.returncode, result.stdout[-2000:],
                                                                    result.stderr[-3000:])
    assert "Not freed memory blocks" not in result.stderr


def test_resync_keeps_the_minimal_reproducer_alive():
    """scripts/repro_zombie_shader_crash.py without the add-on's renderer: a shader drawn in F12 and
    freed from Python's context; with resync_shader_bindings() first in every render it survives
    (without it, Mesa 22.3 llvmpipe segfaults in the second F12)."""
    result = run_child([str(REPO / "scripts" / "repro_zombie_shader_crash.py"), "--resync"])
    assert result.returncode == 0 and "survived" in result.stdout, (result.returncode, result.stdout[-2000:],
                                                                    result.stderr[-3000:])
