"""GLSL source files: where each file comes from (a user folder, the package, add_folder folders, the
shipped copy), #include expansion that knows every line's file and line, and the constants Python and
GLSL share (glsl_define, glsl_enum). Plain Python: compiling and caching is draw/shaders.py.

Where files come from: a user shader folder (shader_reload.py sets it from the add-on preference
or SHADERDEMO_SHADER_DIR), whose files override the packaged ones (glsl/, glsl/lib/, effects/<name>/) by name; and, as the
last resort for a shader that never compiled from the current files, the packaged files as they
were when the add-on was loaded (`_SHIPPED`), which are known to work.
"""

from __future__ import annotations

import os
import re
from contextlib import contextmanager
from pathlib import Path

from .shader_log import GlslProblem

PACKAGE_DIR = Path(__file__).resolve().parent.parent
_INCLUDE = re.compile(r'^\s*#include\s+"([^"]+)"\s*$')


def packaged_files(folder: Path = PACKAGE_DIR) -> dict[str, Path]:
    """Every .glsl file under `folder` by name: glsl/ and glsl/lib/ (shared), effects/<name>/ (an
    effect's own). Names are unique: #include and the user folder refer to files by name alone."""
    files: dict[str, Path] = {}
    for path in sorted(folder.rglob("*.glsl")):
        if path.name in files:
            raise RuntimeError(f"two GLSL files named {path.name}: {files[path.name]} and {path}")
        files[path.name] = path
    return files


PACKAGED = packaged_files()  # file name -> its path in the package
_SHIPPED = {name: path.read_text(encoding="utf-8") for name, path in PACKAGED.items()}  # as loaded: always compiles
_extra_files: dict[str, Path] = {}  # files of add_folder() folders (the tests' probes, the benchmarks' copy pass)
_user_folder: str | None = None
_packaged_override: dict[str, Path] | None = None  # set_packaged_folder
_paths: dict[str, tuple[str | None, str]] = {}  # file name -> (user-folder path, packaged path)
_use_shipped = False
_recording: list | None = None  # (file name, signature) of every file read while a shader builds
_SHARED_CONSTANTS: dict[str, dict[str, int]] = {}  # file -> define -> value Python uses (glsl_define)
_GLSL_ENUMS: dict[str, dict[str, int]] = {}  # prefix -> member -> code: Python's, defined in every shader (glsl_enum)


class GlslError(Exception):
    """A GLSL file could not be read or included; `problem` says where."""

    def __init__(self, problem: GlslProblem) -> None:
        super().__init__(problem.describe())
        self.problem = problem


class GlslText(str):
    """Expanded GLSL that knows, for each of its lines, the (file name, path, line) it came from."""

    origins: tuple

    def __new__(cls, text: str, origins=()):
        value = super().__new__(cls, text)
        value.origins = tuple(origins)
        return value


def set_user_folder(folder: str | os.PathLike | None) -> None:
    """Files in `folder` override the packaged ones by name (None: the packaged files only)."""
    global _user_folder
    folder = os.fspath(folder) if folder is not None else None
    if folder != _user_folder:
        _user_folder = folder
        _paths.clear()


def set_packaged_folder(folder: str | os.PathLike | None) -> None:
    """Read "packaged" files from the tree under `folder` instead of the package's (for benchmarks;
    None: the package's again; the fallback to the shipped sources still uses the package's as loaded)."""
    global _packaged_override
    _packaged_override = packaged_files(Path(folder)) if folder is not None else None
    _paths.clear()


def add_folder(folder: str | os.PathLike) -> None:
    """Make the .glsl files in `folder` loadable by name too (tests' probes, a benchmark's shader):
    GLSL that is not part of the product stays out of the package."""
    for name, path in packaged_files(Path(folder)).items():
        if name in PACKAGED and PACKAGED[name] != path:
            raise RuntimeError(f"{path} has the name of a packaged file, {PACKAGED[name]}")
        _extra_files[name] = path
    _paths.clear()


def packaged_path(name: str) -> str:
    """Where the file `name` is when no user folder has it."""
    files = _packaged_override if _packaged_override is not None else PACKAGED
    path = files.get(name) or _extra_files.get(name)
    return os.fspath(path) if path is not None else os.path.join(PACKAGE_DIR, "glsl", name)


def user_folder() -> str | None:
    return _user_folder


@contextmanager
def shipped_sources(enabled: bool = True):
    """Within the block, load_glsl reads the packaged files as they were when the add-on loaded."""
    global _use_shipped
    previous, _use_shipped = _use_shipped, enabled
    try:
        yield
    finally:
        _use_shipped = previous


def file_signature(name: str):
    """(path, mtime, size, inode) of the file `name` resolves to now, None if there is none: one
    stat when the user folder has the file or there is no user folder."""
    paths = _paths.get(name)
    if paths is None:
        user = os.path.join(_user_folder, name) if _user_folder is not None else None
        paths = _paths[name] = (user, packaged_path(name))
    user, packaged = paths
    if user is not None:
        try:
            st = os.stat(user)
            return (user, st.st_mtime_ns, st.st_size, st.st_ino)
        except OSError:
            pass
    try:
        st = os.stat(packaged)
        return (packaged, st.st_mtime_ns, st.st_size, st.st_ino)
    except OSError:
        return None


def _read(name: str, included_from) -> tuple[str, str]:
    """(text, path) of GLSL file `name`; records it for the shader being built."""
    if _use_shipped:
        if _recording is not None:
            _recording.append((name, "shipped"))
        if name in _SHIPPED:
            return _SHIPPED[name], os.fspath(PACKAGED[name])
        if name in _extra_files:
            return _extra_files[name].read_text(encoding="utf-8"), os.fspath(_extra_files[name])
        signature = None
    else:
        signature = file_signature(name)
        if _recording is not None:
            _recording.append((name, signature))
        if signature is not None:
            try:
                with open(signature[0], encoding="utf-8") as file:
                    text = file.read()
                _check_shared_constants(name, signature[0], text)
                return text, signature[0]
            except UnicodeDecodeError as error:
                raise GlslError(GlslProblem(f"not UTF-8 text ({error.reason} at byte {error.start})", name,
                                            stage="include", path=signature[0])) from None
            except OSError as error:
                raise GlslError(GlslProblem(f"cannot be read: {error.strerror}", name, stage="include",
                                            path=signature[0])) from None
    places = f"{_user_folder} or the add-on" if _user_folder else "the add-on's GLSL files"
    if included_from is None:
        raise GlslError(GlslProblem(f'no GLSL file "{name}" in {places}', name, stage="include"))
    parent, parent_path, line = included_from
    raise GlslError(GlslProblem(f'#include "{name}": no such file in {places}', parent, line, None,
                                "include", parent_path))


def load_glsl(name: str, prelude=()) -> GlslText:
    """Source of a .glsl file with its `#include "file"` lines expanded (once each), knowing the
    file and line of every line. Reads the user folder's copy of each file when it has one.
    `prelude`: files expanded first, as if `name` began by including them (the slot fillers a
    shader variant composes in: draw/composition.py)."""
    seen: set[str] = set()
    lines: list[str] = []
    origins: list[tuple] = []

    def expand(file_name: str, included_from) -> None:
        if file_name in seen:
            return
        seen.add(file_name)
        text, path = _read(file_name, included_from)
        for number, line in enumerate(text.splitlines(), start=1):
            include = _INCLUDE.match(line)
            if include:
                expand(include.group(1), (file_name, path, number))
            else:
                lines.append(line)
                origins.append((file_name, path, number))

    for file_name in (*prelude, name):
        expand(file_name, None)
    return GlslText("\n".join(lines) + "\n", origins)


def glsl_define(file_name: str, define: str) -> int:
    """Integer value of a `#define NAME value` in a packaged GLSL file, so Python and GLSL share one
    constant. Always the packaged file: Python sizes its buffers by it, and a user copy that
    changes the value is reported when a shader is built from it."""
    with shipped_sources():
        text = load_glsl(file_name)
    match = re.search(rf"#define\s+{define}\s+(\d+)", text)
    if match is None:
        raise KeyError(f"{define} is not defined in {file_name}")
    value = int(match.group(1))
    _SHARED_CONSTANTS.setdefault(file_name, {})[define] = value
    return value


_GLSL_NAME = re.compile(r"[A-Z][A-Z0-9_]*")


def glsl_enum(prefix: str, members: dict[str, int]) -> dict[str, int]:
    """Named integer codes that Python decides and GLSL compares with, the other way round from
    glsl_define: every create-info made by shader_info() defines PREFIX_MEMBER as its code (e.g.
    glsl_enum("SHADOW_FILTER", {"NONE": 0, ...}) gives `#define SHADOW_FILTER_NONE 0`), so the GLSL
    names the codes and holds none of their numbers. Returns the codes as a dict, Python's table.

    The defines are the create-info's own (info.define), ahead of our texts' `#line` directives:
    no line is added to our sources, so compile errors still map to their files and lines."""
    codes = dict(members)
    for member, code in codes.items():
        if not _GLSL_NAME.fullmatch(f"{prefix}_{member}") or type(code) is not int:
            raise ValueError(f"glsl_enum {prefix}: {member!r}: {code!r} is not an upper-case name and an int")
    if len(set(codes.values())) != len(codes):
        raise ValueError(f"glsl_enum {prefix}: two members share a code: {codes}")
    taken = {f"{other}_{member}" for other, other_codes in _GLSL_ENUMS.items() if other != prefix
             for member in other_codes}
    clashes = sorted({f"{prefix}_{member}" for member in codes} & taken)
    if clashes:
        raise ValueError(f"glsl_enum {prefix}: {clashes} already named by another enum")
    _GLSL_ENUMS[prefix] = codes  # again (a reloaded module): its codes now
    return codes


def glsl_enum_defines() -> list[tuple[str, str]]:
    """(NAME, value) of every glsl_enum member: what shader_info() defines in each create-info."""
    return [(f"{prefix}_{member}", str(code)) for prefix, codes in _GLSL_ENUMS.items()
            for member, code in codes.items()]


def _check_shared_constants(name: str, path: str, text: str) -> None:
    for define, value in _SHARED_CONSTANTS.get(name, {}).items():
        match = re.search(rf"#define\s+{define}\s+(\d+)", text)
        if match is not None and int(match.group(1)) != value and _recording is not None:
            line = text.count("\n", 0, match.start()) + 1
            _recording.append(("note", GlslProblem(
                f"{define} is {match.group(1)} here but the add-on's Python side uses {value} (read from the "
                f"packaged file): keep {value}", name, line, None, "include", path, "warning")))


@contextmanager
def recording():
    """Within the block, every file read is recorded as (name, signature) in the yielded list (the
    files a shader was built from, so the cache can rebuild it when one changes)."""
    global _recording
    previous, _recording = _recording, []
    try:
        yield _recording
    finally:
        _recording = previous
