"""One Blender (bpy) process and one GPU context for the whole test session, for every folder of
tests/ (the one conftest.py: docs/testing.md, "Layout"). The fixtures every test may ask for: addon,
scene, fresh_shaders, glslang_validator. What is not a fixture is in tests/helpers/ (`helpers` on
sys.path from here)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(Path(__file__).resolve().parent))  # tests/: the helpers package
pytest.register_assert_rewrite("helpers")  # asserts in the helpers report like the tests' own

import bpy  # noqa: E402  (after sys.path: runs Blender in background mode)


@pytest.fixture(scope="session")
def addon():
    import shaderdemo_addon
    from shaderdemo_addon.core import glsl_source

    glsl_source.add_folder(Path(__file__).resolve().parent / "glsl")  # the probes' GLSL (gpu_probe.py)
    shaderdemo_addon.register()
    shaderdemo_addon.blender.gpu_context.ensure()
    yield shaderdemo_addon
    shaderdemo_addon.unregister()


@pytest.fixture
def scene(addon):
    """An empty Shader Demo scene (no world: a known background), removed with its objects afterwards.
    In the Original light units (sun colour x strength x N.L, 0.2 ambient, Saturate), which most tests'
    references assume; tests of the Blender units (test_light_units.py) switch them."""
    scene = bpy.data.scenes.new("test_scene")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"
    scene.render.resolution_x, scene.render.resolution_y = 96, 96
    scene.render.resolution_percentage = 100
    scene.shaderdemo.use_background_override = True
    scene.shaderdemo.background_color = (0.1, 0.2, 0.3, 1.0)
    scene.shaderdemo.sampling.render_samples = 1  # references are of one unjittered sample (test_sampling:
    scene.shaderdemo.sampling.viewport_samples = 1  # several)
    yield scene
    objects = list(scene.objects)
    data = [ob.data for ob in objects if ob.data is not None]
    bpy.data.batch_remove(objects)
    bpy.data.batch_remove([d for d in data if d.users == 0])
    bpy.data.batch_remove([tree for tree in bpy.data.node_groups if tree.users == 0])
    bpy.data.scenes.remove(scene)


@pytest.fixture
def fresh_shaders(addon):
    """The renderer's shader cache, emptied (helpers.renders.fresh_shader_cache): the test's first
    frame compiles every shader it draws. For a fresh cache in the middle of a test, call
    fresh_shader_cache() itself."""
    from helpers.renders import fresh_shader_cache

    return fresh_shader_cache()


def _install_glslang() -> str:
    """Debian's glslang-tools through apt-get, as CI has no other way to get it: '' when it worked,
    else why not (the caller skips with that reason)."""
    import os
    import shutil
    import subprocess

    if shutil.which("apt-get") is None:
        return "apt-get is not available"
    if hasattr(os, "geteuid") and os.geteuid() != 0:
        return "apt-get needs root here"
    env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
    install = ["apt-get", "install", "-y", "--no-install-recommends", "glslang-tools"]
    result = None
    for commands in ([install], [["apt-get", "update"], install]):  # the package lists may be missing
        try:
            for command in commands:
                result = subprocess.run(command, env=env, capture_output=True, text=True, timeout=600)
        except (OSError, subprocess.TimeoutExpired) as error:
            return f"apt-get failed: {error}"
        if shutil.which("glslangValidator") is not None:
            return ""
    return f"apt-get install glslang-tools failed: {(result.stderr or result.stdout).strip()[-300:]}"


@pytest.fixture(scope="session")
def glslang_validator() -> str:
    """Path of Khronos' reference GLSL compiler (glslangValidator), installed when missing (CI
    installs it itself this way); the test skips, saying why, where it cannot be had."""
    import shutil

    path = shutil.which("glslangValidator")
    if path is None:
        reason = _install_glslang()
        path = shutil.which("glslangValidator")
        if path is None:
            pytest.skip(f"glslangValidator (Debian package glslang-tools) is not installed and could not be: {reason}")
    return path
