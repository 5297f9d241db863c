"""The package's layout: its folders are layers that import downwards only, no module imports one that
imports it back, no module is over MAX_LINES, and the bpy-free parts import without Blender."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "shaderdemo_addon"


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
