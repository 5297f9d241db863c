"""GLSL loading and the shader cache: shaders compile on first use, once per process."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Callable

import gpu

GLSL_DIR = Path(__file__).parent / "glsl"
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$', re.MULTILINE)


def shader_info(defines=()) -> gpu.types.GPUShaderCreateInfo:
    """A new create-info with `defines`, each NAME or (NAME, value)."""
    info = gpu.types.GPUShaderCreateInfo()
    for define in defines:
        info.define(*define) if isinstance(define, tuple) else info.define(define)
    return info


def load_glsl(name: str) -> str:
    """Source of a .glsl file with its `#include "file"` lines expanded (once each)."""
    seen: set[str] = set()

    def expand(file_name: str) -> str:
        if file_name in seen:
            return ""
        seen.add(file_name)
        text = (GLSL_DIR / file_name).read_text(encoding="utf-8")
        return _INCLUDE.sub(lambda m: expand(m.group(1)), text)

    return expand(name)


def glsl_define(file_name: str, define: str) -> int:
    """Integer value of a `#define NAME value` in a GLSL file, so Python and GLSL share one constant."""
    match = re.search(rf"#define\s+{define}\s+(\d+)", load_glsl(file_name))
    if match is None:
        raise KeyError(f"{define} is not defined in {file_name}")
    return int(match.group(1))


class ShaderCache:
    """Compiled shaders by name; `compiled_this_frame` feeds the frame statistics."""

    def __init__(self) -> None:
        self._shaders: dict[str, gpu.types.GPUShader] = {}
        self._builders: dict[str, Callable[[], gpu.types.GPUShaderCreateInfo]] = {}
        self.compiled_this_frame: list[str] = []

    def declare(self, name: str, builder: Callable[[], gpu.types.GPUShaderCreateInfo]) -> None:
        """Register how to build a shader; nothing compiles until `get`."""
        self._builders[name] = builder

    def get(self, name: str, builder: Callable[[], gpu.types.GPUShaderCreateInfo] | None = None) -> gpu.types.GPUShader:
        """The compiled shader `name`; `builder` makes one of a family of variants on first use."""
        shader = self._shaders.get(name)
        if shader is None:
            shader = gpu.shader.create_from_info((builder or self._builders[name])())
            self._shaders[name] = shader
            self.compiled_this_frame.append(name)
        return shader

    @property
    def compiled_names(self) -> list[str]:
        return sorted(self._shaders)

    def clear(self) -> None:
        self._shaders.clear()
        self.compiled_this_frame.clear()
