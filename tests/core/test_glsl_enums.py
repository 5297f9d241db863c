"""Enums that Python owns (core/glsl_source.py glsl_enum): Python's tables decide the codes, every
create-info from shader_info() defines them by name (SHADOW_FILTER_PCF3, WAVE_MODE_RADIAL, ...),
and the GLSL names them: no .glsl file defines one of those names or compares what carries one
with a number."""

from __future__ import annotations

import re

import pytest

import shaderdemo_addon  # noqa: F401  (imports every module, so every enum is registered)
from shaderdemo_addon.draw import shaders
from shaderdemo_addon.core import glsl_source
from shaderdemo_addon.core.shader_log import comment_free_lines
from helpers.paths import REPO

# Every GLSL of the repository: the package's, the tests' probes, the benchmarks' copy pass.
GLSL_FILES = sorted(p for folder in ("shaderdemo_addon", "tests/glsl", "benchmarks/glsl")
                    for p in (REPO / folder).rglob("*.glsl"))
PACKAGED = [p for p in GLSL_FILES if (REPO / "shaderdemo_addon") in p.parents]
COMPARISON = r"(?:==|!=|<=|>=|<(?!<)|>(?!>))"
OPERAND = r"[A-Za-z_][\w.\[\]]*"


def python_tables() -> dict[str, dict[str, int]]:
    """Prefix -> the table of codes the package's code holds (a module-level glsl_enum result, found in
    every loaded module of the package), for each enum the shaders are given."""
    import sys

    held = {}
    for name, module in list(sys.modules.items()):
        if name.startswith("shaderdemo_addon") and module is not None:
            for value in vars(module).values():
                if isinstance(value, dict):
                    held[id(value)] = value
    prefixes = sorted({name.rsplit("_", 1)[0] for name in emitted()}, key=len)
    tables = {}
    for prefix, codes in glsl_source._GLSL_ENUMS.items():
        assert id(codes) in held, f"glsl_enum {prefix}: no module of the package holds its table"
        tables[prefix] = held[id(codes)]
    assert prefixes and all(any(p.startswith(prefix) for prefix in tables) for p in prefixes)
    return tables


def emitted() -> dict[str, str]:
    return dict(glsl_source.glsl_enum_defines())


def texts(paths) -> dict[str, str]:
    return {str(p.relative_to(REPO)): p.read_text(encoding="utf-8") for p in paths}


def defines_of(names, sources: dict[str, str]) -> list[str]:
    """`file:line: text` of every #define or #undef of one of `names`."""
    pattern = re.compile(rf"^\s*#\s*(?:define|undef)\s+({'|'.join(map(re.escape, names))})\b")
    return [f"{file}:{number}: {line.strip()}" for file, text in sources.items()
            for number, line in enumerate(text.split("\n"), start=1) if pattern.match(line)]


def carriers_of(names, sources: dict[str, str]) -> set[str]:
    """What the GLSL compares with an enum's names (a uniform, a local, a compile-time define)."""
    alternatives = "|".join(sorted(map(re.escape, names), key=len, reverse=True))
    found = set()
    for text in sources.values():
        code = "\n".join(comment_free_lines(text))
        found.update(re.findall(rf"({OPERAND})\s*(?:==|!=)\s*\b(?:{alternatives})\b", code))
        found.update(re.findall(rf"\b(?:{alternatives})\b\s*(?:==|!=)\s*({OPERAND})", code))
    return found - set(names)


def literal_comparisons(names, sources: dict[str, str]) -> list[str]:
    """`file:line: text` of every comparison of an enum's carrier with a number (comments aside)."""
    problems = []
    for carrier in sorted(carriers_of(names, sources)):
        c = re.escape(carrier)
        pattern = re.compile(rf"(?<![\w.]){c}\s*{COMPARISON}\s*[-+]?\.?\d|\d\.?\s*{COMPARISON}\s*{c}(?![\w.\[])")
        for file, text in sources.items():
            for number, line in enumerate(comment_free_lines(text), start=1):
                if pattern.search(line):
                    problems.append(f"{file}:{number}: {line} ({carrier} carries an enum Python owns)")
    return problems


def test_python_tables_are_what_every_shader_defines():
    tables = python_tables()
    expected = {f"{prefix}_{member}": str(code) for prefix, table in tables.items() for member, code in table.items()}
    assert emitted() == expected
    assert tables["SHADOW_FILTER"] == {"NONE": 0, "PCF3": 1, "PCF5": 2, "POISSON": 3}  # the codes are unchanged
    assert tables["WAVE_MODE"] == {"X": 0, "Y": 1, "CROSSED": 2, "RADIAL": 3}


def test_no_glsl_file_defines_a_code_python_owns():
    assert defines_of(emitted(), texts(GLSL_FILES)) == []
    # the check finds what it must
    assert defines_of(emitted(), {"x.glsl": "void f();\n  #  define WAVE_MODE_RADIAL 3\n"}) == \
        ["x.glsl:2: #  define WAVE_MODE_RADIAL 3"]


def test_every_code_python_emits_is_named_in_the_glsl():
    """A name no shader mentions is dead on one side or misspelt on the other. (A member handled by
    the last `else` is named in a comment there.)"""
    packaged = "\n".join(texts(PACKAGED).values())
    assert [name for name in emitted() if not re.search(rf"\b{name}\b", packaged)] == []


def test_no_glsl_compares_an_enum_with_a_number():
    sources = texts(GLSL_FILES)
    carriers = carriers_of(emitted(), sources)
    assert {"SHADOW_FILTER", "mode", "shading_model", "falloff"} <= carriers
    assert literal_comparisons(emitted(), sources) == []
    # the check finds what it must: a magic number beside the names, in code and in the preprocessor
    mixed = {"y.glsl": "if (mode == INSPECT_MODE_COLOR) {}\n/* mode == 2 in a comment */\nelse if (mode == 2) {}\n"
                       "#if SHADOW_FILTER == SHADOW_FILTER_PCF5\n#elif 3 == SHADOW_FILTER\n#endif\n"}
    assert [p.rsplit(" (", 1)[0] for p in literal_comparisons(emitted(), mixed)] == \
        ["y.glsl:5: #elif 3 == SHADOW_FILTER", "y.glsl:3: else if (mode == 2) {}"]


def probe_info(checks: str) -> shaders.ShaderInfo:
    info = shaders.shader_info()
    info.vertex_in(0, "VEC2", "pos")
    info.fragment_out(0, "VEC4", "out_color")
    info.vertex_source("void main()\n{\n  gl_Position = vec4(pos, 0.0, 1.0);\n}\n")
    info.fragment_source(checks + "void main()\n{\n  out_color = vec4(float(SHADOW_FILTER_POISSON));\n}\n")
    return info


def test_the_codes_reach_the_compiler_with_pythons_values(addon):
    """Every shader_info() create-info defines every code as Python's table has it."""
    checks = "".join(f"#ifndef {name}\n#error {name} is not defined\n#elif {name} != {value}\n"
                     f"#error {name} is not {value}\n#endif\n" for name, value in emitted().items())
    assert shaders.compile_shader(probe_info(checks)) is not None
    with pytest.raises(shaders.ShaderCompileError, match="SHADOW_FILTER_PCF3 is not 2"):  # the probe can fail
        shaders.compile_shader(probe_info("#if SHADOW_FILTER_PCF3 != 2\n#error SHADOW_FILTER_PCF3 is not 2\n#endif\n"))


@pytest.mark.parametrize("prefix, members, message", [
    ("TEST_ENUM", {"A": 0, "B": 0}, "share a code"),
    ("TEST_ENUM", {"lower": 0}, "not an upper-case name"),
    ("TEST_ENUM", {"A": 0.5}, "an int"),
    ("SHADOW", {"FILTER_NONE": 7}, "already named by another enum"),  # SHADOW_FILTER_NONE
])
def test_glsl_enum_refuses_ambiguous_codes(prefix, members, message):
    before = emitted()
    with pytest.raises(ValueError, match=message):
        glsl_source.glsl_enum(prefix, members)
    assert emitted() == before
