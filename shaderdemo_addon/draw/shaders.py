"""Compiling GLSL and the shader cache: shaders compile on first use and rebuild when a file they
were built from changes (live editing); a failed rebuild keeps the last good build, and a shader that
never compiled from the current files falls back to the packaged files as shipped (core/glsl_source.py:
where files come from, #include, shared constants).
"""

from __future__ import annotations

import sys
from dataclasses import dataclass, field
from typing import Callable

import gpu

from ..core import compat, glsl_source
from ..core.glsl_source import GlslError, file_signature, glsl_enum_defines, shipped_sources
from ..core.shader_log import RULER_WORD, GlslProblem, StageText, console_capture, locate_problems


class ShaderInfo:
    """A GPUShaderCreateInfo (which cannot be subclassed) that also keeps the GLSL texts handed to
    each stage, so compile errors can be mapped back to our files. Every other method is the
    create-info's own; `info` is the create-info itself. The texts reach it, each behind a `#line`
    directive (numbered_sources), when `create_info()` is called."""

    def __init__(self) -> None:
        self.info = gpu.types.GPUShaderCreateInfo()
        self.texts: list[StageText] = []
        self._applied = False

    def __getattr__(self, name):
        if name == "info":
            raise AttributeError(name)
        return getattr(self.info, name)

    def typedef_source(self, text: str) -> None:
        self._source("typedef", text)

    def vertex_source(self, text: str) -> None:
        self._source("vertex", text)

    def fragment_source(self, text: str) -> None:
        self._source("fragment", text)

    def compute_source(self, text: str) -> None:
        self._source("compute", text)

    def _source(self, stage: str, text: str) -> None:
        origins = getattr(text, "origins", None) or ((None,) * (text.count("\n") + 1))
        self.texts = [t for t in self.texts if t.stage != stage]  # a stage has one source, as in Blender
        self.texts.append(StageText(stage, str(text), origins))
        self._applied = False

    def create_info(self) -> gpu.types.GPUShaderCreateInfo:
        """The create-info, with every text set."""
        if not self._applied:
            for text, source in zip(self.texts, numbered_sources(self.texts)):
                getattr(self.info, f"{text.stage}_source")(source)
            self._applied = True
        return self.info


def numbered_sources(texts: list[StageText], style: str | None = None) -> list[str]:
    """What to hand Blender for each text: the text behind a `#line` directive, so that the rows
    Blender's log gives (compat.SHADER_LOG_ROWS, `style`) are rows of our texts. Sets each text's
    `first_row`, the row its first line has in the log.

    - "message" (5.0): `#line 1` before each text; the log's echo of the line tells a stage text
      from the typedef one where their rows coincide.
    - "driver" (4.2): the log gives the driver's row and nothing to check it by, so the rows are
      consecutive over a stage's texts: the typedef's are 1..T, the stage texts' from T + 1.
    - "needle" (4.5): rows as for "driver", directives `#line ROW 0`; the log gives a row of the
      whole source counted from its first `#line 1 0`, which is a ruler's: lines `shaderdemo_row 1`,
      `shaderdemo_row 2`, ... inside `#if 0`, placed before the first of our texts the stage
      compiles (the typedef, else each stage text), so the line the log echoes names the row.
    """
    style = style or compat.SHADER_LOG_ROWS
    if style == "message":
        for text in texts:
            text.first_row = 1
        return ["#line 1\n" + text.text for text in texts]
    typedefs = [t for t in texts if t.stage == "typedef"]
    row = 1
    for text in typedefs:
        text.first_row, row = row, row + len(text.code)
    for text in texts:
        if text.stage != "typedef":
            text.first_row = row
    if style != "needle":
        return [f"#line {text.first_row}\n" + text.text for text in texts]

    def last_row(among) -> int:
        return max(t.first_row + len(t.code) - 1 for t in among)

    # The ruler goes where every stage has it: in the typedef (before the stage texts), else in each stage text.
    rulers = {id(typedefs[0]): last_row(texts)} if typedefs else {id(t): last_row([t]) for t in texts}
    sources = []
    for text in texts:
        ruler = ""
        if id(text) in rulers:
            lines = "".join(f"{RULER_WORD} {n}\n" for n in range(1, rulers[id(text)] + 1))
            ruler = f"#if 0\n#line 1 0\n{lines}#endif\n"
        sources.append(f"{ruler}#line {text.first_row} 0\n" + text.text)
    return sources


def shader_info(defines=()) -> ShaderInfo:
    """A new create-info with every glsl_enum's names and `defines`, each NAME or (NAME, value)."""
    info = ShaderInfo()
    for name, value in glsl_enum_defines():
        info.define(name, value)
    for define in defines:
        info.define(*define) if isinstance(define, tuple) else info.define(define)
    return info


class ShaderCompileError(Exception):
    """A shader failed to compile or link; `problems` locate the errors in our files."""

    def __init__(self, problems: list[GlslProblem], log: str = "") -> None:
        super().__init__("; ".join(p.describe() for p in problems))
        self.problems = problems
        self.log = log


def compile_shader(info) -> gpu.types.GPUShader:
    """gpu.shader.create_from_info, raising ShaderCompileError with the errors located in our files
    (a ShaderInfo from shader_info(); a plain create-info works too, with unlocated errors)."""
    texts = getattr(info, "texts", [])
    with console_capture() as console:
        try:
            return gpu.shader.create_from_info(info.create_info() if isinstance(info, ShaderInfo) else info)
        except Exception as error:  # Blender raises a bare Exception for compile errors
            failure = error
    problems = locate_problems(console.text, texts, compat.SHADER_LOG_ROWS)
    if not problems:
        main = next((t.origins[0] for t in texts if t.stage != "typedef" and t.origins and t.origins[0]), None)
        problems = [GlslProblem(f"{failure} (no driver log was captured)", main[0] if main else None,
                                path=main[1] if main else None, stage="link")]
    raise ShaderCompileError(problems, console.text)


class _BuildFailed(Exception):
    def __init__(self, problems, files) -> None:
        super().__init__("; ".join(p.describe() for p in problems))
        self.problems, self.files = problems, files


@dataclass
class _Entry:
    shader: gpu.types.GPUShader
    builder: Callable
    files: dict = field(default_factory=dict)  # file name -> signature when built
    problems: list = field(default_factory=list)  # of the last attempt (errors keep the old shader)
    fallback: bool = False  # drawing the packaged sources: the current files never compiled


class ShaderCache:
    """Compiled shaders by name, each with the files it was built from. `check_files` marks the
    shaders of changed files stale; `get` rebuilds a stale shader and keeps its last good build
    when the rebuild fails. The per-frame lists feed the frame statistics."""

    def __init__(self) -> None:
        self._entries: dict[str, _Entry] = {}
        self._builders: dict[str, Callable[[], ShaderInfo]] = {}
        self._files: dict[str, object] = {}  # every file a shader was built from -> signature last seen
        self._dependents: dict[str, set[str]] = {}
        self._stale: set[str] = set()
        self._pending_changes: list[str] = []
        self.last_check = float("-inf")
        self.frame_notes: list[str] = []
        self.compiled_this_frame: list[str] = []
        self.reloaded_this_frame: list[str] = []
        self.files_changed_this_frame: list[str] = []
        self._used_this_frame: dict[str, None] = {}

    def declare(self, name: str, builder: Callable[[], ShaderInfo]) -> None:
        """Register how to build a shader; nothing compiles until `get`."""
        self._builders[name] = builder

    def get(self, name: str, builder: Callable[[], ShaderInfo] | None = None) -> gpu.types.GPUShader:
        """The compiled shader `name`; `builder` makes one of a family of variants on first use."""
        entry = self._entries.get(name)
        if entry is None or name in self._stale:
            entry = self._build(name, builder or (entry.builder if entry else self._builders[name]), entry)
        self._used_this_frame[name] = None
        return entry.shader

    def begin_frame(self) -> None:
        """Start a frame's lists; file changes found since the last frame count for this one."""
        self.compiled_this_frame = []
        self.reloaded_this_frame = []
        self.files_changed_this_frame = list(dict.fromkeys(self._pending_changes))
        self._pending_changes = []
        self._used_this_frame = {}
        self.frame_notes = []

    def check_files(self) -> list[str]:
        """Names of the files that changed since the last check (one stat each); the shaders built
        from them rebuild on their next use."""
        changed = {name: now for name, seen in self._files.items() if (now := file_signature(name)) != seen}
        for name, now in changed.items():
            self._files[name] = now
            self._stale.update(self._dependents.get(name, ()))
        self._pending_changes.extend(changed)
        return list(changed)

    def reload_all(self) -> None:
        """Rebuild every shader from the current files on its next use."""
        self._stale.update(self._entries)

    def _build(self, name: str, builder: Callable, previous: _Entry | None) -> _Entry:
        self._stale.discard(name)
        if previous is not None:
            self.reloaded_this_frame.append(name)
        fallback = False
        try:
            shader, files, problems = _compile(builder, shipped=False)
            self.compiled_this_frame.append(name)
        except _BuildFailed as failure:
            files, problems = failure.files, failure.problems
            if previous is not None:
                shader, fallback = previous.shader, previous.fallback
            else:
                try:
                    shader, _files, _notes = _compile(builder, shipped=True)
                except _BuildFailed as shipped_failure:  # the add-on's own GLSL: a bug, not a user edit
                    raise ShaderCompileError(shipped_failure.problems) from None
                fallback = True
            keeps = "the add-on's own version" if fallback else "its last good build"
            details = "\n  ".join(p.describe() for p in problems)
            print(f"Shader Demo: {name} did not compile; drawing {keeps}:\n  {details}", file=sys.stderr)
        entry = _Entry(shader, builder, files, problems, fallback)
        self._track(name, previous, files)
        self._entries[name] = entry
        return entry

    def _track(self, name: str, previous: _Entry | None, files: dict) -> None:
        for file_name in previous.files if previous is not None else ():
            users = self._dependents.get(file_name)
            if users is not None:
                users.discard(name)
                if not users and file_name not in files:  # no shader reads it any more: stop watching
                    del self._dependents[file_name]
                    self._files.pop(file_name, None)
        for file_name, signature in files.items():
            self._dependents.setdefault(file_name, set()).add(name)
            seen = self._files.get(file_name, signature)
            if seen != signature:  # changed after the last check: shaders built from the old file are stale
                self._stale.update(self._dependents[file_name] - {name})
                self._pending_changes.append(file_name)
            self._files[file_name] = signature

    def frame_problems(self) -> list[dict]:
        """The distinct problems of the shaders this frame used, each with the shaders it affects
        and what they draw meanwhile (`keeps`), and its warning line (file and line first)."""
        grouped: dict[GlslProblem, list] = {}
        for name in self._used_this_frame:
            entry = self._entries[name]
            for problem in entry.problems:
                grouped.setdefault(problem, []).append((name, entry.fallback))
        problems = []
        for problem, users in grouped.items():
            if problem.severity != "error":
                keeps = "built anyway"
            elif all(fallback for _, fallback in users):
                keeps = "drawing the add-on's own version"
            else:
                keeps = "drawing the last good build"
            names = [name for name, _ in users]
            stage = f", {problem.stage} stage" if problem.stage in ("vertex", "fragment", "compute") else ""
            problems.append({"file": problem.file, "line": problem.line, "column": problem.column,
                             "message": problem.message, "stage": problem.stage, "severity": problem.severity,
                             "path": problem.path, "shaders": names, "keeps": keeps,
                             "warning": f"{problem.describe()} ({', '.join(names)}{stage}; {keeps})"})
        return problems

    def frame_warnings(self) -> list[str]:
        """This frame's notes (e.g. a missing shader folder) and one line per distinct problem."""
        return list(self.frame_notes) + [problem["warning"] for problem in self.frame_problems()]

    def frame_stats(self) -> dict:
        """Statistics keys of this frame's shader work."""
        return {
            "shaders_compiled": list(self.compiled_this_frame),
            "shaders_reloaded": list(self.reloaded_this_frame),
            "shader_files_changed": list(self.files_changed_this_frame),
            "shader_errors": self.frame_problems(),
            "shader_folder": glsl_source.user_folder(),
        }

    @property
    def compiled_names(self) -> list[str]:
        return sorted(self._entries)

    @property
    def watched_files(self) -> list[str]:
        return sorted(self._files)

    def clear(self) -> None:
        self._entries.clear()
        self._files.clear()
        self._dependents.clear()
        self._stale.clear()
        self._pending_changes.clear()
        self.begin_frame()


def _compile(builder: Callable, shipped: bool):
    """(shader, files read, warnings) of one build; raises _BuildFailed with the errors located."""
    with glsl_source.recording() as recorded:
        try:
            with shipped_sources(shipped):
                info = builder()
            shader = compile_shader(info)
        except GlslError as error:
            raise _BuildFailed([error.problem], _read_files(recorded)) from None
        except ShaderCompileError as error:
            raise _BuildFailed(error.problems, _read_files(recorded)) from None
    notes = [problem for kind, problem in recorded if kind == "note"]
    return shader, _read_files(recorded), notes


def _read_files(recorded) -> dict:
    """file name -> signature from a build's record (the shipped fallback records no signature:
    its files are watched as they are now)."""
    files = {}
    for name, signature in recorded:
        if name == "note":
            continue
        files[name] = file_signature(name) if signature == "shipped" else signature
    return files
