"""The package's layout: its folders are layers that import downwards only, no module imports one that
imports it back, no module is over MAX_LINES, and the bpy-free parts import without Blender. And the
tests' own (docs/testing.md, "Layout"): no test module imports another one (what tests share is in
tests/helpers/)."""

from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path
from helpers.paths import PACKAGE, TESTS


def module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, modules: set[str]) -> set[str]:
    """Every package module `path` imports, at the top or inside a function."""
    name = module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            candidates = [target] + [f"{target}.{alias.name}" for alias in node.names]
        elif isinstance(node, ast.Import):
            candidates = [alias.name for alias in node.names]
        else:
            continue
        found.update(c for c in candidates if c in modules and c != name)
    return found


def import_graph() -> dict[str, set[str]]:
    paths = sorted(PACKAGE.rglob("*.py"))
    modules = {module_name(p) for p in paths}
    graph = {module_name(p): imports_of(p, modules) for p in paths}
    for name in graph:  # importing a.b.c runs a/__init__ and a/b/__init__ first: not an edge we wrote
        graph[name] = {t for t in graph[name] if not name.startswith(t + ".")}
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    found, state, stack = [], {}, []

    def visit(node):
        state[node] = "open"
        stack.append(node)
        for nxt in sorted(graph[node]):
            if state.get(nxt) == "open":
                found.append(stack[stack.index(nxt):] + [nxt])
            elif nxt not in state:
                visit(nxt)
        stack.pop()
        state[node] = "done"

    for node in sorted(graph):
        if node not in state:
            visit(node)
    return found


def test_no_import_cycles():
    graph = import_graph()
    assert len(graph) > 40
    assert cycles(graph) == []


# The layers, bottom to top, and which folders each may import (docs/architecture.md, "Module map").
# Data flows one way: Blender -> scene snapshot -> frame graph -> passes -> target.
LAYERS = {
    "core": set(),  # GLSL sources and shared constants, compile-log parsing, cache lifetime, versions
    "scene": {"core"},  # from the depsgraph to plain data
    "draw": {"core", "scene"},  # GPU plumbing: frame graph, packing, shaders, full-screen passes
    "effects": {"core", "scene", "draw"},  # each effect's settings, passes, GLSL and reference
    "render": {"core", "scene", "draw", "effects"},  # the one render path over the registry
    "blender": {"core", "scene", "draw", "effects", "render"},  # what Blender calls: engine, UI, handlers
}
ROOT_MODULE = "shaderdemo_addon"  # the public API: may import every layer


def folder_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ROOT_MODULE


def folder_edges(graph: dict[str, set[str]]) -> dict[tuple[str, str], list[str]]:
    """(folder, folder it imports) -> the module imports that make the edge."""
    edges: dict[tuple[str, str], list[str]] = {}
    for module, targets in graph.items():
        for target in targets:
            pair = (folder_of(module), folder_of(target))
            if pair[0] != pair[1]:
                edges.setdefault(pair, []).append(f"{module} -> {target}")
    return edges


def test_every_folder_is_a_layer():
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert folders == set(LAYERS)


def test_layers_import_downwards_only():
    """Every import between folders (function-level ones included) is one the table allows."""
    wrong = {pair: modules for pair, modules in folder_edges(import_graph()).items()
             if pair[0] != ROOT_MODULE and pair[1] not in LAYERS[pair[0]]}
    assert wrong == {}


def test_layer_table_has_no_pair_importing_each_other():
    assert all(folder not in LAYERS[allowed_folder] for folder, allowed in LAYERS.items() for allowed_folder in allowed)
    assert folder_edges({"shaderdemo_addon.scene.a": {"shaderdemo_addon.blender.b"}}) == {
        ("scene", "blender"): ["shaderdemo_addon.scene.a -> shaderdemo_addon.blender.b"]}


MAX_LINES = 450  # a module over this mixes concerns: split it


def test_no_module_is_over_max_lines():
    long = {str(p.relative_to(PACKAGE)): n for p in PACKAGE.rglob("*.py")
            if (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert long == {}


def test_cycle_finder_finds_a_cycle():
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}}) == [["a", "b", "c", "a"]]


# The parts that are plain Python and numpy: the boundary's rules, tessellation, the cache lifetime, welding,
# the compile-log parser and the cascade fitting. Each file is loaded on its own (a package import
# would run shaderdemo_addon/__init__.py, which registers with Blender).
BPY_FREE = ("scene/boundary.py", "core/cache_lifetime.py", "scene/tessellation.py", "core/shader_log.py",
            "effects/shadows/cascades.py", "scene/welding.py")


def test_bpy_free_parts_import_without_blender():
    """A Python without bpy (this one, with bpy's modules blocked) loads them and runs a little of each."""
    code = ("import sys, importlib.util\n"
            "for blocked in ('bpy', 'gpu', 'mathutils', 'bmesh'): sys.modules[blocked] = None\n"
            f"root = {str(PACKAGE)!r}\n"
            f"for name in {BPY_FREE!r}:\n"
            "    spec = importlib.util.spec_from_file_location(name.replace('/', '_')[:-3], f'{root}/{name}')\n"
            "    module = sys.modules[spec.name] = importlib.util.module_from_spec(spec)\n"
            "    spec.loader.exec_module(module)\n"
            "t = sys.modules['scene_tessellation']\n"
            "print(t.triangles_per_input(4.0, 4.0, 'INTEGER'))\n")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0 and result.stdout.strip() == "16", result.stderr[-2000:]


# The tests' layout: what test files share lives in tests/helpers/ (or is a conftest.py fixture), so no
# test module imports another, which would run the other's module-level code, tie the two files' folders
# together and make a helper look like a test.
CODE_IMPORT = re.compile(r"^[ \t]*(?:from[ \t]+([\w.]+)[ \t]+import[ \t]+([^#\n]+)|import[ \t]+([^#\n]+))", re.M)


def imported_test_modules(source: str) -> list[str]:
    """The test_* modules `source` imports: its import statements (at the top or inside a function,
    relative ones too) and the import lines of the Python it holds in strings (code a subprocess runs)."""
    names = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            names += [node.module or ""] + [".".join(filter(None, (node.module, a.name))) for a in node.names]
        elif isinstance(node, ast.Import):
            names += [a.name for a in node.names]
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            for module, imported, plain in CODE_IMPORT.findall(node.value):
                listed = [n.split(" as ")[0].strip(" ()\\") for n in (imported or plain).split(",")]
                names += [".".join(filter(None, (module, n))) for n in listed] + ([module] if module else [])
    return sorted({n for n in names if any(part.startswith("test_") for part in n.split("."))})


def test_no_test_module_imports_another():
    """Every .py under tests/ (test files, helpers, conftest.py, data scripts) imports no test_* module;
    the rule sees every way of writing one (and not a helper's import)."""
    sample = ('from test_a IMPORT f\nIMPORT tests.blender.test_b as b\nfrom helpers.scenes IMPORT cube\n'
              'def g():\n    from . IMPORT test_c\n    from tests.scene IMPORT (test_d, x)\n'
              'CODE = """\nIMPORT bpy, test_e\nfrom test_f IMPORT h\n"""\n').replace("IMPORT", "import")  # (not this file's)
    assert imported_test_modules(sample) == ["test_a", "test_a.f", "test_c", "test_e", "test_f", "test_f.h",
                                             "tests.blender.test_b", "tests.scene.test_d"]
    paths = sorted(TESTS.rglob("*.py"))
    assert len([p for p in paths if p.name.startswith("test_")]) > 40
    found = {str(p.relative_to(TESTS)): imported_test_modules(p.read_text()) for p in paths}
    assert {path: names for path, names in found.items() if names} == {}
