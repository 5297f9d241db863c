"""Compile errors where they are: capture the log Blender prints when a shader fails, and map its
line numbers back to our .glsl files through the include expansion.

`gpu.shader.create_from_info` raises only "Shader Compile Error, see console for more details";
the driver's messages go to the console through Blender's log (stdout, written by C code). So
the compile runs with the process's stdout/stderr redirected to temporary files, and what was
written is passed on unchanged afterwards. On llvmpipe (Blender 5.0.1) an error reads:

    00:00.476  gpu.shader       | ERROR pyGPU_Shader FragShader:
                                |       |
                                |   282 |   out_color = vec4(f(strength)) + undefined_thing;
                                |       |                                   ^
                                |       | :8:35: Error: `undefined_thing' undeclared

282 is the row in the whole source Blender generated (its preamble, then our text); 8 is the
row after the last `#line` directive before it. Blender turns every `#line` into a `//ine`
comment before the driver sees it but counts rows from it, so each text we hand over starts
with `#line 1` (shaders.ShaderInfo): row 8 is line 8 of our expanded text, typedef sources
included. Each line of an expanded text knows the file and line it came from (shaders.GlslText),
and the echoed source line (comments stripped, as Blender strips them) confirms the row, or
finds it by its text if the rows ever disagree.
"""

from __future__ import annotations

import ctypes
import os
import re
import sys
import tempfile
import threading
from contextlib import contextmanager
from dataclasses import dataclass

_ANSI = re.compile(r"\x1b\[[0-9;]*m")
_STAGE = re.compile(r"\b(VertShader|FragShader|ComputeShader|GeomShader|Linking)\s*:")
STAGE_NAMES = {"VertShader": "vertex", "FragShader": "fragment", "ComputeShader": "compute",
               "GeomShader": "geometry", "Linking": "link"}
_LOCATED = re.compile(r"\|\s(?P<file>[^\s:|]*):(?P<row>\d+)(?::(?P<col>\d+))?:\s+(?P<msg>.+?)\s*$")
_UNLOCATED = re.compile(r"\|\s(?P<msg>(?:Error|Warning|Note):\s.+?)\s*$")
_SOURCE = re.compile(r"(?:^|\|)\s*(?P<row>\d+) \| (?P<text>.*)$")
_SEVERITY = re.compile(r"^(Error|Warning|Note):\s*")
_IDENTIFIER = re.compile(r"`(\w+)'")


@dataclass(frozen=True)
class GlslProblem:
    """One compile, link or include problem, located in our files where that is known."""

    message: str
    file: str | None = None  # file name, as in #include "..."
    line: int | None = None  # 1-based, in that file
    column: int | None = None  # 1-based
    stage: str = ""  # vertex, fragment, compute, link, include, ...
    path: str | None = None  # the file that was read (user folder or the add-on)
    severity: str = "error"

    def where(self) -> str:
        if self.file is None:
            return "(unknown file)"
        if self.line is None:
            return self.file
        return f"{self.file}:{self.line}" + (f":{self.column}" if self.column is not None else "")

    def describe(self) -> str:
        """'common_lib.glsl:12:9: error: syntax error, unexpected ...' (a compiler's format)."""
        return f"{self.where()}: {self.severity}: {self.message}"


@dataclass
class LogItem:
    """One message of Blender's shader log."""

    stage: str
    message: str
    severity: str = "error"
    row: int | None = None  # counted from the last #line before the error (ours: 1 = first line)
    column: int | None = None  # 1-based, as Blender prints it
    source_line: str | None = None  # the offending line as Blender echoed it
    absolute_row: int | None = None  # row in the whole generated source


def parse_blender_log(text: str) -> list[LogItem]:
    """The messages of Blender's shader-error log (see the module docstring for its format)."""
    items: list[LogItem] = []
    stage, source_line, absolute_row = "", None, None
    for raw in _ANSI.sub("", text).splitlines():
        header = _STAGE.search(raw)
        if header and ("ERROR" in raw or "WARNING" in raw or "gpu.shader" in raw):
            stage, source_line, absolute_row = STAGE_NAMES[header.group(1)], None, None
            continue
        if not stage:
            continue
        located = _LOCATED.search(raw)
        if located:
            severity, message = _split_severity(located.group("msg"))
            items.append(LogItem(stage, message, severity, int(located.group("row")),
                                 int(located.group("col")) if located.group("col") else None,
                                 source_line, absolute_row))
            continue
        unlocated = _UNLOCATED.search(raw)
        if unlocated:
            severity, message = _split_severity(unlocated.group("msg"))
            items.append(LogItem(stage, message, severity))
            continue
        source = _SOURCE.search(raw)
        if source:
            absolute_row, source_line = int(source.group("row")), source.group("text")
    return items


def _split_severity(message: str) -> tuple[str, str]:
    match = _SEVERITY.match(message)
    if match:
        return match.group(1).lower(), message[match.end():]
    return ("warning" if message.lower().startswith("warning") else "error"), message


@dataclass
class StageText:
    """A GLSL text handed to one stage (or typedef_source), with the origin of each of its lines."""

    stage: str  # typedef, vertex, fragment, compute
    text: str
    origins: tuple  # per line: (file name, path, line) or None

    def __post_init__(self) -> None:
        self.code = comment_free_lines(self.text)


def comment_free_lines(text: str) -> list[str]:
    """Each line of `text` without comments, whitespace collapsed: what Blender echoes, normalised."""
    lines, in_block = [], False
    for line in text.split("\n"):
        out, i = [], 0
        while i < len(line):
            if in_block:
                end = line.find("*/", i)
                if end < 0:
                    break
                in_block, i = False, end + 2
            elif line.startswith("//", i):
                break
            elif line.startswith("/*", i):
                in_block, i = True, i + 2
            else:
                out.append(line[i])
                i += 1
        lines.append(" ".join("".join(out).split()))
    return lines


def locate(item: LogItem, texts: list[StageText]) -> GlslProblem:
    """Map one log message to the file and line it came from in `texts` (see the module docstring)."""
    stage_texts = [t for t in texts if t.stage == item.stage]
    typedefs = [t for t in texts if t.stage == "typedef"]
    candidates = stage_texts + typedefs if item.stage != "link" else [t for t in texts if t.stage != "typedef"] + typedefs
    echoed = " ".join(item.source_line.split()) if item.source_line is not None else None
    found = None
    if item.row is not None:
        for text in candidates:  # the row, confirmed by the echoed text
            if 1 <= item.row <= len(text.code) and (echoed is None or text.code[item.row - 1] == echoed):
                if echoed is not None or text in stage_texts:
                    found = (text, item.row)
                    break
    if found is None and echoed:  # the echoed text alone, nearest the row
        matches = [(text, index + 1) for text in candidates for index, code in enumerate(text.code) if code == echoed]
        if matches:
            found = min(matches, key=lambda m: (m[0] not in stage_texts, abs(m[1] - (item.row or 0))))
    if found is None and item.row is not None and stage_texts and item.row <= len(stage_texts[0].code):
        found = (stage_texts[0], item.row)  # unconfirmed: trust Blender's row
    if found is None:  # link errors name no line: find the identifier they name
        identifier = _IDENTIFIER.search(item.message)
        if identifier:
            word = re.compile(rf"\b{re.escape(identifier.group(1))}\b")
            found = next(((text, index + 1) for text in candidates for index, code in enumerate(text.code)
                          if word.search(code)), None)
    column = item.column
    if found is not None:
        text, row = found
        origin = text.origins[row - 1] if row - 1 < len(text.origins) else None
        if origin is not None:
            name, path, line = origin
            stage = "typedef" if text.stage == "typedef" else item.stage  # the same in every stage
            return GlslProblem(item.message, name, line, column, stage, path, item.severity)
    main = next((t for t in stage_texts if t.origins and t.origins[0]), None)
    if main is not None:
        return GlslProblem(item.message, main.origins[0][0], None, None, item.stage, main.origins[0][1], item.severity)
    return GlslProblem(item.message, None, None, None, item.stage, None, item.severity)


def locate_problems(log: str, texts: list[StageText]) -> list[GlslProblem]:
    """Every error of a failed compile, located; warnings are left out."""
    problems = []
    for item in parse_blender_log(log):
        if item.severity != "error":
            continue
        problem = locate(item, texts)
        if problem not in problems:
            problems.append(problem)
    return problems


class ConsoleCapture:
    text: str = ""


# File descriptors are per process: two threads capturing at once would restore each other's sinks.
_capture_lock = threading.RLock()


@contextmanager
def console_capture():
    """Collect what native code writes to stdout and stderr while the block runs (Blender logs
    shader errors there), then pass it on to where it was going. Yields an object whose `.text`
    holds it after the block. Without usable file descriptors, captures nothing."""
    with _capture_lock:
        with _redirected_console() as capture:
            yield capture


@contextmanager
def _redirected_console():
    capture = ConsoleCapture()
    saved: list[int] = []
    try:
        sys.stdout.flush()
        sys.stderr.flush()
        saved.append(os.dup(1))
        saved.append(os.dup(2))
    except (OSError, ValueError, AttributeError):  # no console to capture (e.g. closed descriptors)
        for fd in saved:
            os.close(fd)
        yield capture
        return
    sinks = [tempfile.TemporaryFile(), tempfile.TemporaryFile()]
    try:
        os.dup2(sinks[0].fileno(), 1)
        os.dup2(sinks[1].fileno(), 2)
        yield capture
    finally:
        _flush_c_streams()
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        chunks = []
        for fd, (sink, original) in enumerate(zip(sinks, saved), start=1):
            sink.seek(0)
            data = sink.read()
            sink.close()
            os.close(original)
            if data:
                chunks.append(data.decode("utf-8", "replace"))
                try:
                    while data:
                        data = data[os.write(fd, data):]
                except OSError:
                    pass
        capture.text = "".join(chunks)


def _flush_c_streams() -> None:
    """Blender's log writes unbuffered; flush C stdio anyway, in case a driver prints through it."""
    try:
        ctypes.CDLL(None).fflush(None)
    except (OSError, AttributeError, TypeError):
        pass
