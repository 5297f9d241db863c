"""Compile errors where they are: capture the log Blender prints when a shader fails, and map its
line numbers back to our .glsl files through the include expansion.

`gpu.shader.create_from_info` raises only "Shader Compile Error, see console for more details";
the driver's messages go to the console through Blender's log (stdout, written by C code). So
the compile runs with the process's stdout/stderr redirected to temporary files, and what was
written is passed on unchanged afterwards.

The driver (llvmpipe) says `SOURCE:ROW(COLUMN): error: ...`, ROW counted from the last
`#line ROW SOURCE` it saw. What Blender prints of it depends on its version (compat.SHADER_LOG_ROWS),
and shaders.numbered_sources puts a `#line` before each text we hand over to suit:

- 5.0 ("message") turns every `#line` into a `//ine` comment the driver never sees, but counts rows
  from it, so each text starts with `#line 1`:

      00:00.476  gpu.shader       | ERROR pyGPU_Shader FragShader:
                                  |       |
                                  |   282 |   out_color = vec4(f(strength)) + undefined_thing;
                                  |       |                                   ^
                                  |       | :8:35: Error: `undefined_thing' undeclared

  282 is the row in the whole source Blender generated; 8 the row in our text (a typedef text's
  rows too), confirmed by the echoed line (comments stripped, as Blender strips them), which finds
  it by its text if the rows ever disagree.
- 4.5 ("needle") passes `#line` on, and prints only the row of the whole source that it gets by
  adding ROW to the lines before the first `#line 1 SOURCE`; the line it echoes there is the one
  to read. Our texts number their rows consecutively (`#line 1 0` for the typedef's, `#line 46 0`
  for a stage text after a 45-row typedef), SOURCE 0 (Mesa reports 0 for some errors whatever
  was set), and a ruler inside `#if 0` holds the first `#line 1 0`, followed by lines
  `shaderdemo_row 1`, `shaderdemo_row 2`, ...: the echoed line names the row.

      ERROR (gpu.shader): pyGPU_Shader FragShader:
            |
        381 | shaderdemo_row 56
            |  ^
            | Error: syntax error, unexpected '}', expecting ',' or ';'

- 4.2 ("driver") passes `#line` on and prints ROW as if it counted the whole source, echoing an
  unrelated line of Blender's preamble; the rows are consecutive as on 4.5 (`#line 46`):

      ERROR (gpu.shader): pyGPU_Shader FragShader:
            |
         56 | #define char3 int3
            |  ^
            | Error: syntax error, unexpected '}', expecting ',' or ';'

On 4.x a `file:row:col:` before the message names one of Blender's files from the whole-source row
and is ignored. Each line of an expanded text knows the file and line it came from (glsl_source.GlslText):
row 56 above is row 56 - 46 + 1 = 11 of the fragment text (line 9 of common_lib.glsl, which that text
includes, where a missing `;` on line 8 shows).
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
_BODY = re.compile(r"^\s*(?P<row>\d*) \|(?: (?P<text>.*))?$")  # "  470 | text", "      | text"
# A message: `[file]:row[:col]: ` (5.0; on 4.x a place in the whole source) then `Error: text`, or the
# driver's own words where Blender does not recognise them (`preprocessor error: #error ...`).
_KIND = r"(?P<kind>(?:[a-z]+ )?(?:[Ee]rror|[Ww]arning|[Nn]ote)):\s*"
_MESSAGE = re.compile(rf"^(?:(?P<file>[^\s:|]*):(?P<row>\d+)(?::(?P<col>\d+))?:\s+(?:{_KIND})?|{_KIND.replace('kind', 'bare')})"
                      r"(?P<msg>.*?)\s*$")
_IDENTIFIER = re.compile(r"`(\w+)'")
RULER_WORD = "shaderdemo_row"  # the ruler's lines on Blender 4.5 (shaders.numbered_sources)
_RULER = re.compile(rf"^\s*{RULER_WORD} (\d+)\s*$")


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
    row: int | None = None  # the driver's row, as our #line directives number it (StageText.first_row)
    column: int | None = None  # 1-based, as Blender prints it
    source_line: str | None = None  # the offending line as Blender echoed it (None: it echoed no line of ours)
    absolute_row: int | None = None  # row in the whole generated source


def parse_blender_log(text: str, rows: str = "message") -> list[LogItem]:
    """The messages of Blender's shader-error log. `rows` is how its Blender version says where an
    error is (compat.SHADER_LOG_ROWS; the module docstring has the formats): every version prints,
    per message, an optional blank `|` line (a new place), the offending line (`  470 | text`, or
    `      | text` for another column of the same row) with a caret line under it, then the
    message, `:ROW:COL: Error: ...` on 5.0 and `Error: ...` on 4.x. A message with no line above it
    since the last blank line is at no known place; one right after another message is at its place."""
    items: list[LogItem] = []
    stage, indent = "", None
    place = (None, None, None)  # (absolute row, echoed text, caret column) of the messages that follow
    absolute_row, caret_due = None, False
    for raw in _ANSI.sub("", text).splitlines():
        header = _STAGE.search(raw)
        if header and ("ERROR" in raw or "WARNING" in raw or "gpu.shader" in raw):
            stage, place, absolute_row, caret_due = STAGE_NAMES[header.group(1)], (None, None, None), None, False
            bar = raw.find("| ", 0, header.start())  # 5.0: "00:00.476  gpu.shader       | ERROR ..."
            indent = bar if bar >= 0 else None
            continue
        if not stage:
            continue
        if indent is not None:  # 5.0 continues its log lines under the header's bar
            if raw[:indent].strip() or raw[indent:indent + 1] != "|":
                continue
            raw = raw[indent + 2:]
        body = _BODY.match(raw)
        if body is None:
            continue
        line = body.group("text") or ""
        if caret_due:  # the line under an echoed source line: a caret under the column, if known
            caret_due = False
            caret = line.find("^")
            column = caret + 1 if caret >= 0 and not line[:caret].strip() else None
            place = (place[0], place[1], column)
            continue
        if body.group("row"):
            absolute_row = int(body.group("row"))
            place, caret_due = (absolute_row, line, None), True
            continue
        message = _MESSAGE.match(line)
        if message:
            items.append(_item(stage, message, place, rows))
            continue
        if not line.strip():  # a new place follows
            place = (None, None, None)
            continue
        place, caret_due = (absolute_row, line, None), True  # another column of the row echoed last
    return items


def _item(stage: str, message: re.Match, place: tuple, rows: str) -> LogItem:
    kind, text = message.group("kind") or message.group("bare"), message.group("msg")
    if kind is None:  # a located message in no words Blender knows
        severity = "warning" if text.lower().startswith("warning") else "error"
    else:
        severity = kind.split()[-1].lower()
        text = f"{kind}: {text}" if " " in kind else text  # "preprocessor error: #error ..." as the driver said it
    absolute_row, echoed, column = place
    if rows == "message":  # 5.0: the row counts from the last #line, ours for our texts (whatever file it names)
        if message.group("row") is None:
            return LogItem(stage, text, severity, None, None, echoed, absolute_row)
        column = int(message.group("col")) if message.group("col") else column
        return LogItem(stage, text, severity, int(message.group("row")), column, echoed, absolute_row)
    # 4.x: a `file:row:col:` Blender puts before the message counts the whole source: not ours
    row = None
    ruler = _RULER.match(echoed) if echoed is not None else None
    if ruler:  # 4.5: the ruler's line names the row
        row, echoed = int(ruler.group(1)), None
    elif rows == "driver" and absolute_row is not None:  # 4.2: the driver's row, with an unrelated line
        row, echoed = absolute_row, None
    return LogItem(stage, text, severity, row, column if absolute_row is not None else None, echoed, absolute_row)


@dataclass
class StageText:
    """A GLSL text handed to one stage (or typedef_source), with the origin of each of its lines."""

    stage: str  # typedef, vertex, fragment, compute
    text: str
    origins: tuple  # per line: (file name, path, line) or None
    first_row: int = 1  # the row of its first line in the driver's numbering (shaders.numbered_sources)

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
        covering = [(text, item.row - text.first_row) for text in candidates
                    if 0 <= item.row - text.first_row < len(text.code)]
        if echoed is not None:  # the row, confirmed by the echoed text
            found = next(((text, index) for text, index in covering if text.code[index] == echoed), None)
        elif covering:  # nothing to confirm it by: a stage text's row, else the typedef's
            found = next(((text, index) for text, index in covering if text in stage_texts), covering[0])
    if found is None and echoed:  # the echoed text alone, nearest the row
        matches = [(text, index) for text in candidates for index, code in enumerate(text.code) if code == echoed]
        if matches:
            found = min(matches, key=lambda m: (m[0] not in stage_texts, abs(m[0].first_row + m[1] - (item.row or 0))))
    if found is None and item.row is not None:  # unconfirmed: trust Blender's row
        found = next(((text, item.row - text.first_row) for text in stage_texts
                      if 0 <= item.row - text.first_row < len(text.code)), None)
    if found is None:  # link errors name no line: find the identifier they name
        identifier = _IDENTIFIER.search(item.message)
        if identifier:
            word = re.compile(rf"\b{re.escape(identifier.group(1))}\b")
            found = next(((text, index) for text in candidates for index, code in enumerate(text.code)
                          if word.search(code)), None)
    column = item.column
    if found is not None:
        text, index = found
        origin = text.origins[index] if index < len(text.origins) else None
        if origin is not None:
            name, path, line = origin
            stage = "typedef" if text.stage == "typedef" else item.stage  # the same in every stage
            return GlslProblem(item.message, name, line, column, stage, path, item.severity)
    main = next((t for t in stage_texts if t.origins and t.origins[0]), None)
    if main is not None:
        return GlslProblem(item.message, main.origins[0][0], None, None, item.stage, main.origins[0][1], item.severity)
    return GlslProblem(item.message, None, None, None, item.stage, None, item.severity)


def locate_problems(log: str, texts: list[StageText], rows: str = "message") -> list[GlslProblem]:
    """Every error of a failed compile, located; warnings are left out. `rows`: as parse_blender_log."""
    problems = []
    for item in parse_blender_log(log, rows):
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
