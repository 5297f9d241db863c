"""The main job's EXR output (`render_all.py --format EXR --blend FILE`): a multilayer EXR per scene as
Blender's F12 writes it, holding every view layer and the passes each asks for under Blender's names
(`<view layer>.<pass>.<channel>`, read back with the OpenEXR library), listed in the job's timings,
with the numbers, bit for bit, of an F12 of the same scene in this process; an unknown codec is
refused before anything renders."""

from __future__ import annotations

import json
import subprocess
import sys

import bpy
import numpy as np
from helpers.paths import REPO
from helpers.exr import compression, read_passes
from helpers.pass_scenes import every_pass_scene
from helpers.renders import f12, multilayer_exr

SIZE = (64, 48)


def render_all(*args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(REPO / "scripts" / "render_all.py"), *args],
                          capture_output=True, text=True, timeout=300)


def test_render_all_writes_the_passes_of_a_blend_files_view_layers(addon, scene, tmp_path):
    layer = every_pass_scene(scene)  # every pass we make and light groups; a second layer "Second.Layer"
    scene.render.resolution_x, scene.render.resolution_y = 96, 96  # the file's own size: --size wins
    blend = tmp_path / "passes.blend"
    bpy.data.libraries.write(str(blend), {scene}, fake_user=True)  # this scene and what it uses, alone
    result = render_all("--blend", str(blend), "--out", str(tmp_path / "out"), "--size", "x".join(map(str, SIZE)),
                        "--frames", "1", "--format", "EXR", "--demos", scene.name)
    assert result.returncode == 0, result.stderr[-2000:]
    written = json.loads((tmp_path / "out" / "timings.json").read_text())["demos"][scene.name]
    path = tmp_path / "out" / written["file"]
    assert written["file"] == f"{scene.name}.exr" and written["exr_codec"] == "ZIP" and written["views"] == []
    assert compression(path) == {"ZIP_COMPRESSION"}

    # the timings name what the file holds, which is what the view layers ask for
    passes = read_passes(path, written["layers"])
    listed = {(name, p): len(letters) for name, layer in written["layers"].items() for p, letters in layer.items()}
    assert {key: pixels.shape[-1] for key, pixels in passes.items()} == listed
    asked = {"Combined", "Depth", "Mist", "Normal", "Position", "IndexOB", "IndexMA", "Shadow", "Emit", "Env",
             "Outline", "Cel Band", "Pre-Blur", "Combined_key", "Combined_fill", "Shadow_Key.001"}
    assert set(written["layers"]) == {"ViewLayer", "Second.Layer"}
    assert set(written["layers"]["ViewLayer"]) == asked
    assert written["layers"]["Second.Layer"] == {"Combined": "RGBA", "Normal": "XYZ", "Position": "XYZ"}
    assert all(pixels.shape[:2] == SIZE[::-1] for pixels in passes.values())

    # the numbers of F12 in this process, at the same size, bit for bit (another process, the same frame:
    # tests/blender/test_farm_frames.py)
    scene.render.resolution_x, scene.render.resolution_y = SIZE
    multilayer_exr(scene, tmp_path / "here.exr")
    f12(scene, layer, write_still=True)
    here = read_passes(tmp_path / "here.exr", written["layers"])
    assert set(here) == set(passes)
    for key, pixels in passes.items():
        assert np.array_equal(pixels, here[key]), (key, float(np.abs(pixels - here[key]).max()))
    assert np.ptp(passes["ViewLayer", "Depth"]) > 0 and passes["ViewLayer", "Outline"][..., 3].max() > 0.5


def test_render_all_refuses_an_unknown_codec(tmp_path):
    result = render_all("--out", str(tmp_path), "--format", "EXR", "--exr-codec", "JPEG", "--demos", "cel")
    assert result.returncode == 2 and "invalid choice: 'JPEG'" in result.stderr
    assert not any(tmp_path.iterdir())
