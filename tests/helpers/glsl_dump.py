"""Run under bpy by tests/render/test_glsl_validation.py: compile every shader the code can build with Mesa
writing each stage as compiled (MESA_SHADER_DUMP_PATH, read by Mesa at each compile), one folder per
shader, and print {"folder": name} as JSON. Usage: python glsl_dump.py OUT_DIR"""

import json
import os
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository

import bpy  # noqa: E402, F401  (Blender in background mode)

import shaderdemo_addon  # noqa: E402
from shaderdemo_addon.render import shader_variants  # noqa: E402
from shaderdemo_addon.draw import shaders  # noqa: E402

out = Path(sys.argv[1])
shaderdemo_addon.register()
shaderdemo_addon.blender.gpu_context.ensure()
folders, failed = {}, {}
for index, (name, builder) in enumerate(shader_variants.every_shader().items()):
    folder = out / f"{index:04d}"
    folder.mkdir(parents=True)
    os.environ["MESA_SHADER_DUMP_PATH"] = str(folder)
    try:
        shaders.compile_shader(builder())
    except shaders.ShaderCompileError as error:
        failed[name] = str(error)
    folders[folder.name] = name
os.environ.pop("MESA_SHADER_DUMP_PATH")
shaderdemo_addon.unregister()
print(json.dumps({"folders": folders, "failed": failed}))
