"""The docs and comments name what exists, and what they enumerate is read from the repository, not
kept by hand: every path named in README.md, docs/*.md, GLSL comments and Python docstrings and
comments exists (a path in an output folder, out/ or dist/, is one a command of the repository writes:
the same answer before and after the commands ran); the manual lists every setting path the registry
declares, and nothing else; docs/testing.md names every test folder and helper, every test file says
what it checks, and the page states no test count or suite time (they go stale)."""

from __future__ import annotations

import ast
import fnmatch
import io
import os
import re
import tokenize
from functools import lru_cache
from pathlib import Path, PurePosixPath

from helpers.boundary import setting_paths
from helpers.paths import REPO

PACKAGE = REPO / "shaderdemo_addon"
TESTS = REPO / "tests"
OWNERS = ("Scene", "Object", "Light")

# Named in the docs but never in the repository: Blender's own tool, users' files in command lines,
# files a benchmark writes while it runs.
NOT_REPOSITORY_FILES = {
    "blender_ext.py": "Blender's extension tool, shipped in the bpy wheel",
    "scene.blend": "a user's file in an example command line",
    "file.blend": "a user's file in an example command line",
    "index.md": "benchmarks/accuracy/run.py writes it into its output folder",
    "bench_frag.glsl": "benchmarks/bench_shader_reload.py writes it into a temporary folder",
}
PATH_TOKEN = re.compile(r"[\w.<>*/\-]+")
DOTTED_NAME = re.compile(r"\bshaderdemo_addon(?:\.\w+)+")
LINK = re.compile(r"\]\(([^)\s#]*)#([^)\s]+)\)")


@lru_cache(maxsize=None)
def output_folders() -> frozenset[str]:
    """The output folders .gitignore names at the top (/dist/, /out/, /report/): what the commands
    write, present or not (render_demos.sh makes out/), never the repository's files."""
    return frozenset(line.strip("/") for line in (REPO / ".gitignore").read_text().split()
                     if line.startswith("/") and line.endswith("/"))


@lru_cache(maxsize=None)
def repository_files() -> tuple[Path, ...]:
    """Every file of the checkout: not hidden folders (.git, venvs, caches) nor the output folders."""
    found = []
    for folder, subfolders, files in os.walk(REPO):
        top = Path(folder) == REPO
        subfolders[:] = [d for d in subfolders if not d.startswith(".") and d != "__pycache__"
                         and not (top and d in output_folders())]
        found += [Path(folder) / name for name in files]
    return tuple(sorted(found))


@lru_cache(maxsize=None)
def folder_names() -> frozenset[str]:
    """What a path's first segment must be for a token with a '/' to be taken as a path (else it is
    prose: 'on/off', '1/4', 'OUT/<name>.md'). The output folders always are, whether they exist yet or
    not, so that a token means the same on a fresh clone and after the commands ran."""
    names = {p.name for path in repository_files() for p in path.relative_to(REPO).parents if p.name}
    present = {p.name for p in REPO.iterdir()} - output_folders()
    return frozenset(names | present | output_folders() | {".", ".."})


@lru_cache(maxsize=None)
def folders_commands_write() -> frozenset[str]:
    """The output folders a command of the repository writes by default: a Python file of scripts/ or
    benchmarks/ holds the folder's name as a string in its code (`REPO / "out"`, `--out-dir` ... "dist")."""
    written = set()
    for path in repository_files():
        if path.suffix == ".py" and path.relative_to(REPO).parts[0] in ("scripts", "benchmarks"):
            written.update(node.value for node in ast.walk(ast.parse(path.read_text()))
                           if isinstance(node, ast.Constant) and node.value in output_folders())
    return frozenset(written)


def made_by_a_command(token: str) -> bool:
    """A path in an output folder (`out/benchmarks/`, `dist/shaderdemo-0.1.0.zip`) is right when a
    command writes that folder; what it holds is the command's, so not looked for on disk (out/ may
    hold anything or not exist)."""
    return token.split("/")[0] in folders_commands_write()


@lru_cache(maxsize=None)
def file_names() -> frozenset[str]:
    return frozenset(p.name for p in repository_files())


@lru_cache(maxsize=None)
def suffixes() -> frozenset[str]:
    """A bare token is a file name when it ends as some repository file does (.py, .glsl, .md, ...)."""
    return frozenset(p.suffix for p in repository_files() if p.suffix)


def glsl_comments(text: str) -> str:
    return "\n".join(re.findall(r"//[^\n]*|/\*.*?\*/", text, re.S))


def python_comments(text: str) -> str:
    """Comments and docstrings (not code: its strings are checked by running it)."""
    found = [t.string for t in tokenize.generate_tokens(io.StringIO(text).readline) if t.type == tokenize.COMMENT]
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            found.append(ast.get_docstring(node, clean=False) or "")
    return "\n".join(found)


def named_texts() -> list[tuple[Path, str]]:
    """(file, the text of it that names paths): README and docs whole, GLSL and Python comments."""
    texts = [(p, p.read_text()) for p in (REPO / "README.md", *sorted((REPO / "docs").glob("*.md")))]
    for path in repository_files():
        if path.suffix == ".glsl":
            texts.append((path, glsl_comments(path.read_text())))
        elif path.suffix == ".py":
            texts.append((path, python_comments(path.read_text())))
    return texts


def path_tokens(text: str):
    """Tokens that name repository paths: with a '/' after a repository folder's name
    (`effects/blur/`, `shaderdemo_addon/scene/data/`), or ending as repository files do (`lit_frag.glsl`).
    URLs and absolute or Blender-relative paths (`//render/`) are not the repository's."""
    for match in PATH_TOKEN.finditer(text):
        token = match.group(0).rstrip(".-")
        if not token or token.startswith(("/", "-")) or text[max(match.start() - 1, 0)] == ":":
            continue
        if "/" in token:
            if token.split("/")[0] in folder_names():
                yield token
        elif PurePosixPath(token).suffix in suffixes() and PurePosixPath(token).stem:
            yield token


def path_exists(token: str, folder: Path) -> bool:
    """Relative to the naming file's folder, the repository or the package; a bare file name anywhere
    in the repository. `<name>` stands for any one name (`effects/<name>/settings.py`)."""
    pattern = re.sub(r"<[^>]*>", "*", token)
    is_folder, pattern = pattern.endswith("/"), pattern.rstrip("/")
    if "/" not in token:
        return (folder / pattern).exists() or any(fnmatch.fnmatch(name, pattern) for name in file_names())
    for base in (folder, REPO, PACKAGE):
        matches = base.glob(pattern) if "*" in pattern else [base / pattern] if (base / pattern).exists() else []
        if any(m.is_dir() or not is_folder for m in matches):
            return True
    return is_test_file_by_name(token)


def is_test_file_by_name(token: str) -> bool:
    """`tests/<file>` with no folder names the one file of that name in tests/'s folders (tests/test_fog.py:
    tests/effects/test_fog.py): the form of the add-on's and the benchmarks' comments, and of history
    quoted in the docs, from before the folders. A path with a folder must be the file's own."""
    parts = token.split("/")
    if len(parts) != 2 or parts[0] != "tests" or not parts[1] or any(c in token for c in "<>*"):
        return False
    return len([p for p in repository_files() if p.name == parts[1] and TESTS in p.parents]) == 1


@lru_cache(maxsize=None)
def module_names(path: Path) -> frozenset[str]:
    """The names a module binds at its top level (functions, classes, assignments, imports)."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and node.col_offset == 0:
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((alias.asname or alias.name).split(".")[0] for alias in node.names)
        elif isinstance(node, (ast.Assign, ast.AnnAssign)) and node.col_offset == 0:
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            names.update(n.id for t in targets for n in ast.walk(t) if isinstance(n, ast.Name))
    return frozenset(names)


def dotted_name_exists(dotted: str) -> bool:
    """`shaderdemo_addon.render.renderer.last_frame_stats`: modules down to one, then a name it binds."""
    here = REPO
    parts = dotted.split(".")
    for index, part in enumerate(parts):
        if (here / part).is_dir() and index + 1 < len(parts):
            here = here / part
        elif (here / part).is_dir() or (here / f"{part}.py").is_file():
            module = here / part / "__init__.py" if (here / part).is_dir() else here / f"{part}.py"
            return index + 1 == len(parts) or parts[index + 1] in module_names(module)
        else:
            return (here / "__init__.py").is_file() and part in module_names(here / "__init__.py")
    return True


def missing_names() -> list[str]:
    missing = []
    for path, text in named_texts():
        where = path.relative_to(REPO)
        for t in sorted(set(path_tokens(text))):
            if t in NOT_REPOSITORY_FILES:
                continue
            if "/" in t and t.split("/")[0] in output_folders():
                missing += [] if made_by_a_command(t) else [f"{where}: {t} (no command writes {t.split('/')[0]}/)"]
            elif not path_exists(t, path.parent):
                missing.append(f"{where}: {t}")
        missing += [f"{where}: {d}" for d in sorted(set(DOTTED_NAME.findall(text))) if not dotted_name_exists(d)]
    return missing


def heading_anchors(path: Path) -> set[str]:
    """GitHub's anchors of a Markdown file's headings (lower case, punctuation dropped, '-' for ' ')."""
    text = re.sub(r"```.*?```", "", path.read_text(), flags=re.S)
    return {re.sub(r"[^\w\- ]", "", h.strip().lower()).replace(" ", "-")
            for h in re.findall(r"^#+\s+(.*)$", text, re.M)}


def test_every_path_named_in_docs_and_comments_exists():
    assert missing_names() == []


def test_every_link_anchor_is_a_heading():
    broken = []
    for path in (REPO / "README.md", *sorted((REPO / "docs").glob("*.md"))):
        for target, anchor in LINK.findall(path.read_text()):
            page = (path.parent / target).resolve() if target else path
            if page.suffix == ".md" and anchor not in heading_anchors(page):
                broken.append(f"{path.relative_to(REPO)}: {target}#{anchor}")
    assert broken == []


def test_the_path_rule_sees_moved_files():
    """The stale names issue 23 found are caught, prose with slashes is not taken for paths."""
    glsl = PACKAGE / "effects" / "blur"
    assert not path_exists("effects/blur.py", glsl) and path_exists("effects/blur/__init__.py", glsl)
    assert list(path_tokens("packed by effects/blur.py.")) == ["effects/blur.py"]
    assert not path_exists("shaderdemo_addon/data/", REPO) and path_exists("shaderdemo_addon/scene/data/", REPO)
    assert path_exists("lit_frag.glsl", REPO / "docs") and not path_exists("cel.py", REPO / "docs")
    assert list(path_tokens("on/off, 1/4, OUT/<name>.md, https://example.org/a.py, //render/frame_")) == []
    assert not dotted_name_exists("shaderdemo_addon.render.shaders") and dotted_name_exists(
        "shaderdemo_addon.draw.shaders.ShaderCache")
    # A test file by its name alone, from before the folders; a wrong folder or name is still caught.
    assert path_exists("tests/test_fog.py", REPO) and path_exists("tests/effects/test_fog.py", REPO)
    assert not path_exists("tests/scene/test_fog.py", REPO) and not path_exists("tests/test_no_such.py", REPO)
    assert path_exists("tests/material_cases.py", REPO) and not path_exists("tests/conftest.py/x", REPO)
    # Output folders are paths with or without the folder on disk, made by a command, not looked up.
    assert {"out", "dist", "report"} <= output_folders() <= folder_names()
    assert list(path_tokens("JSON to out/benchmarks/, the zip dist/shaderdemo-0.1.0.zip")) == [
        "out/benchmarks/", "dist/shaderdemo-0.1.0.zip"]
    assert made_by_a_command("out/benchmarks/") and made_by_a_command("report/blur.md")
    assert not made_by_a_command("docs/benchmarks.md") and not path_exists("docs/no_such_page.md", REPO)
    assert not any(path.relative_to(REPO).parts[0] in output_folders() for path in repository_files())


def manual_setting_paths() -> set[str]:
    """The paths the manual's "Settings in Python" table lists: each owner's own fields, then
    `effect`: `field`, ... groups (`Scene.shaderdemo.blur.sigma`)."""
    text = (REPO / "docs" / "manual.md").read_text()
    section = text.split("\n## Settings in Python\n", 1)[1].split("\n## ", 1)[0]
    paths = set()
    for owner, cell in re.findall(r"^\| `(\w+\.shaderdemo)` \| (.*) \|$", section, re.M):
        own, *groups = cell.split(";")
        paths.update(f"{owner}.{name}" for name in re.findall(r"`(\w+)`", own))
        for group in groups:
            effect, fields = group.split(":", 1)
            effect = effect.strip().strip("`")
            paths.update(f"{owner}.{effect}.{name}" for name in re.findall(r"`(\w+)`", fields))
    return paths


def test_the_manual_lists_every_setting_path():
    registry = {f"{owner}.shaderdemo.{path}" for owner in OWNERS for path in setting_paths(owner)}
    listed = manual_setting_paths()
    assert registry - listed == set(), "settings the manual does not list"
    assert listed - registry == set(), "the manual lists settings that do not exist"


def test_every_test_file_says_what_it_checks():
    """The test files are listed by the file system, not by docs/testing.md: each one's docstring says
    what it checks; the page names no test file that does not exist, every folder of test files
    (`tests/<folder>/`; none at the top of tests/) and every helper module and conftest.py (by its path
    in tests/ or in the repository: `tests/helpers/scenes.py`)."""
    import ast

    text = (REPO / "docs" / "testing.md").read_text()
    tests = {p.relative_to(TESTS).as_posix(): p for p in sorted(TESTS.rglob("test_*.py"))}
    undocumented = [name for name, path in tests.items() if not (ast.get_docstring(ast.parse(path.read_text())) or "").strip()]
    assert undocumented == []
    assert set(re.findall(r"\btest_\w+\.py\b", text)) <= {p.name for p in tests.values()}, "names of test files that do not exist"
    assert [name for name in tests if "/" not in name] == [], "test files at the top of tests/, in no layer's folder"
    folders = {f"tests/{name.rsplit('/', 1)[0]}/" for name in tests}
    assert {folder for folder in folders if f"`{folder}`" not in text} == set(), "test folders the page does not name"
    helpers = {p.relative_to(TESTS).as_posix() for p in TESTS.rglob("*.py")
               if p.relative_to(TESTS).parts[0] not in ("data", "__pycache__") and "__pycache__" not in p.parts} - set(tests)
    assert "conftest.py" in helpers and "helpers/scenes.py" in helpers
    assert {name for name in helpers if f"`{name}`" not in text and f"`tests/{name}`" not in text} == set(), (
        "helpers the page does not name")


def test_testing_md_states_no_test_count_or_suite_time():
    text = (REPO / "docs" / "testing.md").read_text()
    counts = re.findall(r"\b\d[\d,]* (?:tests|passed)\b", text)
    times = re.findall(r"\b\d+(?:[.–-]\d+)? ?(?:s|min|seconds|minutes)\b", text)
    assert counts == [] and times == []
