"""The extension as a user gets it, and a clean process exit. Each case needs its own Blender
process (a private HOME, or the exit-time leak report), so these run bpy in a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from helpers.paths import REPO


def run_bpy(code: str, home: Path, timeout: int = 180) -> subprocess.CompletedProcess:
    env = dict(os.environ, HOME=str(home), PYTHONPATH=str(REPO))
    env.pop("BLENDER_USER_RESOURCES", None)
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], env=env, cwd=str(home),
                          capture_output=True, text=True, timeout=timeout)


def last_json(stdout: str) -> dict:
    return json.loads([line for line in stdout.splitlines() if line.startswith("{")][-1])


def test_zip_builds_validates_installs_and_renders(tmp_path):
    from scripts.build_extension import build

    zip_path = build(tmp_path / "dist")
    assert zip_path.name == "shaderdemo-0.1.0.zip"
    result = run_bpy(f"""
        import json, bpy, addon_utils
        bpy.ops.extensions.package_install_files(filepath={str(zip_path)!r}, repo="user_default",
                                                 enable_on_install=True)
        import bl_ext.user_default.shaderdemo as ext
        assert "bl_ext.user_default.shaderdemo" in bpy.context.preferences.addons
        from bl_ext.user_default.shaderdemo import demos
        scene = demos.demo_scene("DIRECTIONAL_LIGHTS")
        image = ext.render_image(scene, 64, 36)
        bpy.ops.mesh.shaderdemo_teapot_add(resolution=4)  # its patch data shipped in the zip
        # Live editing through the add-on preference: the operator copies the GLSL and, with no folder
        # set yet, makes its folder the Shader Folder; an edit there shows in the next render.
        import os
        folder = os.path.join(os.getcwd(), "my_shaders")
        bpy.ops.shaderdemo.copy_shaders(directory=folder)
        prefs = bpy.context.preferences.addons["bl_ext.user_default.shaderdemo"].preferences
        lit_frag = os.path.join(folder, "lit_frag.glsl")
        text = open(lit_frag).read()
        open(lit_frag, "w").write(text.replace("out_color = surface_final_color(color, s.base.a);", "out_color = vec4(color, 0.5);"))
        edited = ext.render_image(scene, 64, 36)
        live = {{"pref": prefs.shader_dir == folder, "alpha": [float(image[18, 32, 3]), float(edited[18, 32, 3])],
                "folder": ext.last_frame_stats()["shader_folder"] == folder}}
        print(json.dumps({{"live": live, "teapot_faces": len(bpy.context.active_object.data.polygons), "shape": list(image.shape), "max": float(image[..., :3].max()),
                          "centre": image[18, 32, :3].tolist(), "corner": image[0, 0, :3].tolist(),
                          "passes": ext.last_frame_stats()["passes"], "engine": ext.engine.ShaderDemoRenderEngine.is_registered,
                          "module": ext.__name__}}))
        bpy.ops.preferences.addon_disable(module="bl_ext.user_default.shaderdemo")
        print("DISABLED", ext.engine.ShaderDemoRenderEngine.is_registered, hasattr(bpy.types.Scene, "shaderdemo"))
    """, tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    report = last_json(result.stdout)
    assert report["module"] == "bl_ext.user_default.shaderdemo" and report["engine"]
    assert report["shape"] == [36, 64, 4] and report["passes"] == ["lit_objects"]
    assert report["teapot_faces"] == 32 * 4 * 4
    assert report["live"] == {"pref": True, "alpha": [1.0, 0.5], "folder": True}
    assert sum(report["centre"]) > sum(report["corner"]) + 0.5  # the lit sphere, not the background
    assert "DISABLED False False" in result.stdout  # unregistered: engine and properties gone
    assert "Not freed memory blocks" not in result.stderr


def test_register_twice_settings_saved_and_no_leak_at_exit(tmp_path):
    blend = tmp_path / "saved.blend"
    result = run_bpy(f"""
        import json, bpy, numpy as np
        import shaderdemo_addon as sd
        sd.register(); sd.register()  # a second call is a no-op
        scene = sd.demos.demo_scene("DIRECTIONAL_LIGHTS")
        scene.shaderdemo.ambient_color = (0.05, 0.1, 0.15)
        scene.shaderdemo.wireframe.enabled = True
        scene.objects["Sphere"].shaderdemo.shading_model = "UNLIT"
        first = sd.render_image(scene, 32, 18)
        scene.shaderdemo.property_unset("light_units")  # as a demo scene saved before Light Units existed
        bpy.ops.wm.save_as_mainfile(filepath={str(blend)!r})
        sd.unregister(); sd.unregister()
        sd.register()
        bpy.ops.wm.open_mainfile(filepath={str(blend)!r})
        scene = bpy.data.scenes["Shader Demo: Directional Lights"]
        again = sd.render_image(scene, 32, 18)
        print(json.dumps({{"ambient": list(scene.shaderdemo.ambient_color),
                          "wire": scene.shaderdemo.wireframe.enabled,
                          "model": scene.objects["Sphere"].shaderdemo.shading_model,
                          "units": [scene.shaderdemo.light_units, scene.shaderdemo.is_property_set("light_units")],
                          "same": bool(np.array_equal(first, again)),
                          "passes": sd.last_frame_stats()["passes"]}}))
        sd.unregister()
        print("SCENE_PROP_GONE", not hasattr(bpy.types.Scene, "shaderdemo"))
        menu = [f.__module__ for f in bpy.types.VIEW3D_MT_mesh_add._dyn_ui_initialize()]
        print("ADD_MENU_CLEAN", "shaderdemo_addon.blender.operators" not in menu, hasattr(bpy.types, "MESH_OT_shaderdemo_teapot_add"))
    """, tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    report = last_json(result.stdout)
    assert np.allclose(report["ambient"], (0.05, 0.1, 0.15))
    assert report["wire"] and report["model"] == "UNLIT" and report["same"]
    assert report["units"] == ["ORIGINAL", True]  # an old demo scene keeps its units, written on load
    assert report["passes"] == ["lit_objects", "wireframe"]
    assert "SCENE_PROP_GONE True" in result.stdout
    assert "ADD_MENU_CLEAN True False" in result.stdout
    assert "Not freed memory blocks" not in result.stderr, result.stderr[-2000:]



def test_exiting_without_unregister_is_clean(tmp_path):
    result = run_bpy("""
        import bpy
        import shaderdemo_addon as sd
        sd.register()
        scene = sd.demos.demo_scene("SHADOWS")
        sd.render_image(scene, 32, 18)
        print("RENDERED", sd.last_frame_stats()["passes"])
    """, tmp_path)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "RENDERED" in result.stdout and "Not freed memory blocks" not in result.stderr
    assert "Freeing memory after the leak detector" not in result.stderr


def test_exiting_with_the_free_clock_timer_running_is_clean(tmp_path):
    """Everything C holds of ours at exit (classes, handlers, the wave's redraw timer) is let go first:
    on Blender 4.2 and 4.5 one left behind keeps `bpy` alive, and Blender never shuts down (4.2
    segfaults, 4.5 leaks and hangs; see docs/testing.md)."""
    result = run_bpy("""
        import bpy
        import shaderdemo_addon as sd
        sd.register()
        scene = sd.demos.demo_scene("WAVE")
        sd.render_image(scene, 32, 18)
        sd.effects.wave.request_free_clock(True)  # what a viewport frame of a free-running wave does
        print("TIMER", sd.effects.wave.free_clock_running())
    """, tmp_path, timeout=90)
    assert result.returncode == 0, result.stderr[-2000:]
    assert "TIMER True" in result.stdout
    assert "Not freed memory blocks" not in result.stderr
    assert "Freeing memory after the leak detector" not in result.stderr


def test_one_copy_registered_at_a_time(tmp_path):
    """With the installed extension enabled, registering the repository package refuses (naming both)
    and leaves the extension working; unregistering the refused copy changes nothing; with the
    extension disabled the repository copy registers, and enabling the extension then refuses in turn.
    Blender's disable at exit raises nothing."""
    from scripts.build_extension import build

    zip_path = build(tmp_path / "dist")
    result = run_bpy(f"""
        import json, bpy, addon_utils
        bpy.ops.extensions.package_install_files(filepath={str(zip_path)!r}, repo="user_default",
                                                 enable_on_install=True)
        import bl_ext.user_default.shaderdemo as ext
        import shaderdemo_addon as repo
        report = {{}}
        try:
            repo.register()
            report["refused"] = None
        except repo.AlreadyRegistered as error:
            report["refused"] = str(error)
        repo.unregister()  # never registered: nothing to undo
        scene = ext.demos.demo_scene("DIRECTIONAL_LIGHTS")
        report["ext_renders"] = float(ext.render_image(scene, 16, 16)[..., :3].max())
        report["ext_engine"] = ext.engine.ShaderDemoRenderEngine.is_registered
        report["repo_engine"] = repo.engine.ShaderDemoRenderEngine.is_registered
        report["scene_props"] = hasattr(bpy.types.Scene, "shaderdemo")

        bpy.ops.preferences.addon_disable(module="bl_ext.user_default.shaderdemo")
        repo.register()
        report["repo_renders"] = float(repo.render_image(scene, 16, 16)[..., :3].max())
        try:
            ext.register()
            report["ext_refused"] = None
        except ext.AlreadyRegistered as error:
            report["ext_refused"] = str(error)
        report["repo_still_renders"] = float(repo.render_image(scene, 16, 16)[..., :3].max())
        report["repo_engine_after"] = repo.engine.ShaderDemoRenderEngine.is_registered
        repo.unregister()
        bpy.ops.preferences.addon_enable(module="bl_ext.user_default.shaderdemo")
        report["ext_back"] = float(ext.render_image(scene, 16, 16)[..., :3].max())
        print(json.dumps(report))
    """, tmp_path)
    assert result.returncode == 0, result.stderr[-3000:]
    report = last_json(result.stdout)
    assert "'bl_ext.user_default.shaderdemo'" in report["refused"] and "'shaderdemo_addon'" in report["refused"]
    assert "addon_disable" in report["refused"]
    assert report["ext_engine"] and not report["repo_engine"] and report["scene_props"]
    assert report["ext_renders"] > 0.3 and report["repo_renders"] > 0.3 and report["repo_still_renders"] > 0.3
    assert "'shaderdemo_addon'" in report["ext_refused"] and "'bl_ext.user_default.shaderdemo'" in report["ext_refused"]
    assert report["repo_engine_after"] and report["ext_back"] > 0.3
    assert "Traceback" not in result.stderr and "Not freed memory blocks" not in result.stderr, result.stderr[-3000:]
