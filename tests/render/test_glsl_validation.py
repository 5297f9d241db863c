"""Shaders that compile on every driver, not only on Mesa: every shader the code can build (enumerated
from its builders: shaderdemo_addon/render/shader_variants.py) is compiled here with Mesa writing each stage as
Blender generated it (MESA_SHADER_DUMP_PATH), and each stage must pass Khronos' reference compiler,
glslangValidator, which NVIDIA, AMD and Intel drivers' front ends agree with far better than llvmpipe's
permissive one. The conftest installs glslang-tools through apt-get where it is missing (CI included);
the test skips, saying why, where it cannot."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from helpers.paths import HELPERS, REPO

STAGES = {"VS": "vert", "FS": "frag", "CS": "comp"}


def test_every_shader_variant_passes_the_reference_compiler(glslang_validator, tmp_path):
    (tmp_path / "startup").mkdir()  # Blender's own shaders at start-up (Mesa reads the variable per compile)
    env = dict(os.environ, PYTHONPATH=str(REPO), MESA_SHADER_DUMP_PATH=str(tmp_path / "startup"))
    result = subprocess.run([sys.executable, str(HELPERS / "glsl_dump.py"), str(tmp_path)], env=env,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stderr[-3000:]
    report = json.loads([line for line in result.stdout.splitlines() if line.startswith("{")][-1])
    assert report["failed"] == {}, report["failed"]  # Mesa compiles every one
    names = report["folders"]
    for expected in ("blur_pass_13", "blur_pass_7_linear", "blur_pass_7_quad_y", "blur_downscale_4",
                     "outline_hull", "outline_edges", "shadow_depth", "inspect", "wireframe",
                     "lit[suns=32,local=16,shadows=4,filter=3,scene_normal,scene_light]",
                     "cel[suns=0,local=0,shadows=0]", "cel[suns=1,local=1,shadows=2,filter=2]"):
        assert expected in names.values(), expected

    stages = []
    for folder, name in names.items():
        files = sorted((tmp_path / folder).glob("*.glsl"))
        assert {f.name.split("_")[0] for f in files} >= {"VS", "FS"}, (name, [f.name for f in files])
        stages += [(name, f) for f in files]

    def validate(item):
        name, path = item
        stage = STAGES[path.name.split("_")[0]]
        run = subprocess.run([glslang_validator, "-S", stage, str(path)], capture_output=True, text=True, timeout=120)
        return name, path.name, run.returncode, (run.stdout + run.stderr).strip()

    # the harness catches what it must: a stage with an undeclared name is rejected
    broken = tmp_path / "FS_broken.glsl"
    first_fragment = next(path for _name, path in stages if path.name.startswith("FS_"))
    broken.write_text(first_fragment.read_text().replace("void main()", "void main_broken() { undeclared_x = 1.0; }\nvoid main()", 1))
    assert validate(("broken", broken))[2] != 0

    with ThreadPoolExecutor(max_workers=2) as pool:
        results = list(pool.map(validate, stages))
    errors = [f"{name} ({file}):\n{output}" for name, file, code, output in results if code != 0]
    assert not errors, f"{len(errors)} of {len(results)} stages rejected:\n\n" + "\n\n".join(errors[:10])
    print(f"{len(names)} shaders, {len(results)} stages validated by {glslang_validator}")
