"""Live shader editing: a user shader folder (a temporary copy of the GLSL) whose edits show on the
next frame, compile errors located in our files while the frame keeps the last good build."""

from __future__ import annotations

import os
import time
from pathlib import Path

import bpy
import numpy as np
import pytest
from helpers.panels import drawn_labels
from helpers.renders import fresh_shader_cache
from helpers.scenes import ortho_camera, sphere, sun

from shaderdemo_addon.blender import shader_reload
from shaderdemo_addon.draw import shaders
from shaderdemo_addon.core import glsl_source
from shaderdemo_addon.render.renderer import get_renderer
from shaderdemo_addon.core.shader_log import StageText, comment_free_lines, locate_problems, parse_blender_log

LIT = "lit[suns=1,local=0,shadows=0]"
SIZE = 32
CENTRE = (SIZE // 2, SIZE // 2)  # on the sphere
CORNER = (0, 0)  # background


@pytest.fixture
def shader_folder(addon, tmp_path, monkeypatch) -> Path:
    """A copy of the packaged GLSL made by the operator, in use through SHADERDEMO_SHADER_DIR."""
    folder = tmp_path / "shaders"
    monkeypatch.setenv(shader_reload.ENV_VAR, str(folder))
    assert bpy.ops.shaderdemo.copy_shaders(directory=str(folder)) == {"FINISHED"}
    yield folder
    monkeypatch.delenv(shader_reload.ENV_VAR)
    shader_reload.apply_folder_setting()  # the next test's frames read the packaged files again


@pytest.fixture
def lit_sphere(scene):
    sphere(scene, segments=16, rings=8)
    ortho_camera(scene)
    sun(scene, "Sun", (1.0, 1.0, 1.0), (0.3, 0.2, 1.0))
    return scene


def rewrite(path: Path, text: str) -> None:
    """Save `text` as an editor would. Two writes within one tick of a coarse file clock can share
    an mtime; a person's saves are seconds apart, so move the mtime on if it did not change."""
    before = path.stat()
    path.write_text(text, encoding="utf-8")
    after = path.stat()
    if (after.st_mtime_ns, after.st_size) == (before.st_mtime_ns, before.st_size):
        os.utime(path, ns=(after.st_atime_ns, before.st_mtime_ns + 10_000_000))


def edit(path: Path, old: str, new: str) -> str:
    """Replace `old` (exactly once) by `new` in a file; returns the previous text."""
    text = path.read_text(encoding="utf-8")
    assert text.count(old) == 1, old
    rewrite(path, text.replace(old, new))
    return text


def insert_line(path: Path, line: int, code: str) -> str:
    """Insert `code` so that it becomes line `line` (1-based); returns the previous text."""
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    lines.insert(line - 1, code)
    rewrite(path, "\n".join(lines))
    return text


def frame(addon, scene):
    return addon.render_image(scene, SIZE, SIZE), addon.last_frame_stats()


def test_edit_error_and_fix_in_a_user_copy(addon, lit_sphere, shader_folder):
    scene = lit_sphere
    before, stats = frame(addon, scene)
    assert stats["shader_folder"] == str(shader_folder) and LIT in stats["shaders_compiled"]
    assert before[CENTRE][3] == 1.0 and before[CENTRE][:3].sum() > before[CORNER][:3].sum() + 0.3

    # A frame with no changed file recompiles and reports nothing.
    again, stats = frame(addon, scene)
    assert stats["shaders_compiled"] == [] and stats["shaders_reloaded"] == []
    assert stats["shader_files_changed"] == [] and stats["shader_errors"] == [] and stats["warnings"] == []
    assert np.array_equal(before, again)

    # A constant in the lit fragment shader: the next render follows it.
    edit(shader_folder / "lit_frag.glsl", "out_color = surface_final_color(color, s.base.a);", "out_color = vec4(color, 0.5);")
    edited, stats = frame(addon, scene)
    assert stats["shader_files_changed"] == ["lit_frag.glsl"]
    assert stats["shaders_compiled"] == [LIT] and stats["shaders_reloaded"] == [LIT]
    on_sphere = before[..., 3] == 1.0
    on_sphere &= np.any(before[..., :3] != before[CORNER][:3], axis=-1)
    assert on_sphere.sum() > SIZE * SIZE // 4
    assert np.all(edited[on_sphere, 3] == 0.5) and np.array_equal(edited[..., :3], before[..., :3])
    assert np.array_equal(edited[~on_sphere], before[~on_sphere])

    # A syntax error on a known line of a file included twice over (lit_frag -> lighting_lib ->
    # common_lib): a warning naming that file and line, and the previous good image.
    good_common = insert_line(shader_folder / "common_lib.glsl", 7, "  float broken = ;")
    broken, stats = frame(addon, scene)
    assert np.array_equal(broken, edited)
    assert stats["shader_files_changed"] == ["common_lib.glsl"]
    assert stats["shaders_compiled"] == [] and stats["shaders_reloaded"] == [LIT]
    [error] = stats["shader_errors"]
    assert (error["file"], error["line"], error["stage"]) == ("common_lib.glsl", 7, "fragment")
    assert "syntax error" in error["message"] and error["shaders"] == [LIT]
    assert error["path"] == str(shader_folder / "common_lib.glsl")
    [warning] = stats["warnings"]
    assert warning.startswith("common_lib.glsl:7:") and "syntax error" in warning
    assert "drawing the last good build" in warning

    # The panels say it: the main panel names the place, Last Frame has the driver's message.
    from shaderdemo_addon.blender import ui

    shown = drawn_labels(ui.VIEW3D_PT_shaderdemo_stats) + drawn_labels(ui.VIEW3D_PT_shaderdemo_scene, scene)
    assert "common_lib.glsl, line 7, column 18" in shown and error["message"] in shown
    assert "GLSL error at common_lib.glsl:7: see Last Frame" in shown
    assert f"{LIT}: drawing the last good build" in shown

    # Until the file changes again, the broken shader is not retried, and the warning stays.
    still, stats = frame(addon, scene)
    assert np.array_equal(still, edited) and stats["shaders_reloaded"] == [] and stats["warnings"] == [warning]

    # Fixing the file clears the warning on the next frame.
    rewrite(shader_folder / "common_lib.glsl", good_common)
    fixed, stats = frame(addon, scene)
    assert stats["shaders_compiled"] == [LIT] and stats["warnings"] == [] and stats["shader_errors"] == []
    assert np.array_equal(fixed, edited)


def test_f12_picks_up_an_edit_and_keeps_the_image_on_an_error(addon, lit_sphere, shader_folder, tmp_path):
    from helpers.renders import render_to_exr

    lit_sphere.render.resolution_x = lit_sphere.render.resolution_y = SIZE
    before = render_to_exr(lit_sphere, tmp_path / "before.exr")
    edit(shader_folder / "lit_frag.glsl", "out_color = surface_final_color(color, s.base.a);", "out_color = vec4(color, 0.5);")
    after = render_to_exr(lit_sphere, tmp_path / "after.exr")
    assert before[CENTRE][3] == 1.0 and after[CENTRE][3] == 0.5
    insert_line(shader_folder / "lighting_lib.glsl", 2, "float broken = ;")
    kept = render_to_exr(lit_sphere, tmp_path / "kept.exr")
    assert np.array_equal(kept, after)
    assert addon.last_frame_stats()["warnings"][0].startswith("lighting_lib.glsl:2:")


@pytest.mark.parametrize("file_name, line, code, stage, message", [
    ("vertex_slot.glsl", 5, "float slot_oops = undeclared_thing;", "vertex", "undeclared_thing"),
    ("lighting_lib.glsl", 2, "vec3 broken_call() { return sun_lambert(); }", "fragment", "sun_lambert"),
    ("frame_data.glsl", 2, "struct Broken { float x }; ", "typedef", "syntax error"),
    ("lit_frag.glsl", 3, "#error oops here", "fragment", "#error oops here"),  # Mesa: "preprocessor error: ..."
])
def test_errors_are_located_in_every_kind_of_file(addon, lit_sphere, shader_folder, file_name, line, code, stage,
                                                  message):
    good, _stats = frame(addon, lit_sphere)
    insert_line(shader_folder / file_name, line, code)
    image, stats = frame(addon, lit_sphere)
    assert np.array_equal(image, good)
    located = [(e["file"], e["line"], e["stage"]) for e in stats["shader_errors"]]
    assert (file_name, line, stage) in located, stats["shader_errors"]
    assert any(message in e["message"] for e in stats["shader_errors"])


def test_an_error_on_a_line_that_appears_many_times_is_located(addon, lit_sphere, shader_folder):
    # A missing ';' at the end of common_lib.glsl line 8 is reported on line 9, "}", a line the
    # lit fragment text has dozens of: the log's text cannot place it, its row must.
    good, _stats = frame(addon, lit_sphere)
    edit(shader_folder / "common_lib.glsl", ": fallback;", ": fallback")
    image, stats = frame(addon, lit_sphere)
    assert np.array_equal(image, good)
    [error] = stats["shader_errors"]
    assert (error["file"], error["line"], error["column"], error["stage"]) == ("common_lib.glsl", 9, 2, "fragment")
    assert "unexpected '}'" in error["message"]


def test_missing_include_is_reported_at_the_include_line(addon, lit_sphere, shader_folder):
    good, _stats = frame(addon, lit_sphere)
    insert_line(shader_folder / "lit_frag.glsl", 2, '#include "no_such_lib.glsl"')
    image, stats = frame(addon, lit_sphere)
    [error] = stats["shader_errors"]
    assert (error["file"], error["line"]) == ("lit_frag.glsl", 2) and "no_such_lib.glsl" in error["message"]
    assert np.array_equal(image, good)
    # Creating the missing file is a change too: the shader is rebuilt with it.
    (shader_folder / "no_such_lib.glsl").write_text("/* now it exists */\n")
    image, stats = frame(addon, lit_sphere)
    assert "no_such_lib.glsl" in stats["shader_files_changed"] and stats["shaders_compiled"] == [LIT]
    assert stats["warnings"] == [] and np.array_equal(image, good)
    # A file no shader includes any more is no longer watched.
    assert "no_such_lib.glsl" in get_renderer().shaders.watched_files
    edit(shader_folder / "lit_frag.glsl", '#include "no_such_lib.glsl"\n', "")
    _image, stats = frame(addon, lit_sphere)
    assert stats["shaders_compiled"] == [LIT] and "no_such_lib.glsl" not in get_renderer().shaders.watched_files


def test_a_shader_that_never_compiled_draws_the_packaged_version(addon, lit_sphere, shader_folder, monkeypatch):
    monkeypatch.delenv(shader_reload.ENV_VAR)
    packaged, _stats = frame(addon, lit_sphere)
    monkeypatch.setenv(shader_reload.ENV_VAR, str(shader_folder))
    fresh_shader_cache()  # nothing compiled yet: there is no last good build
    insert_line(shader_folder / "lit_frag.glsl", 5, "  this is not glsl")
    image, stats = frame(addon, lit_sphere)
    assert np.array_equal(image, packaged)
    assert stats["warnings"]  # Mesa reports two errors here, both at lit_frag.glsl:5:3
    for warning in stats["warnings"]:
        assert warning.startswith("lit_frag.glsl:5:") and "drawing the add-on's own version" in warning


def test_reload_shaders_rebuilds_what_the_frame_uses(addon, lit_sphere):
    first, _stats = frame(addon, lit_sphere)
    addon.reload_shaders()
    image, stats = frame(addon, lit_sphere)
    assert stats["shaders_compiled"] == [LIT] and stats["shaders_reloaded"] == [LIT]
    assert np.array_equal(image, first)
    _image, stats = frame(addon, lit_sphere)
    assert stats["shaders_compiled"] == []


def test_a_missing_folder_is_a_warning_and_the_packaged_shaders_draw(addon, lit_sphere, tmp_path, monkeypatch):
    packaged, _stats = frame(addon, lit_sphere)
    monkeypatch.setenv(shader_reload.ENV_VAR, str(tmp_path / "not_there"))
    image, stats = frame(addon, lit_sphere)
    assert np.array_equal(image, packaged) and stats["shader_folder"] is None
    assert any("not_there" in w and "does not exist" in w for w in stats["warnings"])
    monkeypatch.delenv(shader_reload.ENV_VAR)
    assert shader_reload.apply_folder_setting() is None


def test_a_copy_that_changes_a_constant_python_shares_is_reported(addon, lit_sphere, shader_folder):
    edit(shader_folder / "frame_data.glsl", "#define MAX_SHADOWS 8", "#define MAX_SHADOWS 3")
    _image, stats = frame(addon, lit_sphere)
    assert any(w.startswith("frame_data.glsl:") and "MAX_SHADOWS is 3" in w and "uses 8" in w
               for w in stats["warnings"]), stats["warnings"]


def test_copy_operator_keeps_edits_unless_asked(addon, tmp_path):
    folder = tmp_path / "copies"
    copied, kept = shader_reload.copy_shaders(folder)
    packaged = sorted(glsl_source.PACKAGED)
    assert copied == packaged and kept == []
    (folder / "lit_frag.glsl").write_text("// mine\n")
    assert bpy.ops.shaderdemo.copy_shaders(directory=str(folder)) == {"FINISHED"}
    assert (folder / "lit_frag.glsl").read_text() == "// mine\n"
    assert bpy.ops.shaderdemo.copy_shaders(directory=str(folder), overwrite=True) == {"FINISHED"}
    assert (folder / "lit_frag.glsl").read_text() == glsl_source.PACKAGED["lit_frag.glsl"].read_text()


def test_viewport_checks_at_most_every_interval_and_watches_only_while_shown(addon, lit_sphere, shader_folder):
    from types import SimpleNamespace

    from shaderdemo_addon.blender.engine import viewport_camera
    from shaderdemo_addon.blender.render_api import evaluated_depsgraph

    depsgraph = evaluated_depsgraph(lit_sphere)
    camera = lit_sphere.camera.evaluated_get(depsgraph)
    region_3d = SimpleNamespace(view_matrix=camera.matrix_world.inverted(),
                                window_matrix=camera.calc_matrix_camera(depsgraph, x=SIZE, y=SIZE))
    view = viewport_camera(SimpleNamespace(width=SIZE, height=SIZE), region_3d)
    renderer = get_renderer()
    for _settle in range(2):  # the first frame checks (and builds from the copies), the second sees no change
        renderer.shaders.last_check = float("-inf")
        _texture, stats = renderer.render(depsgraph, view, "VIEWPORT", interactive=True)
    assert stats["shader_files_changed"] == [] and stats["shaders_compiled"] == []
    assert shader_reload.watch_running()  # a Shader Demo viewport frame starts the file watch
    edit(shader_folder / "lit_frag.glsl", "out_color = surface_final_color(color, s.base.a);", "out_color = vec4(color, 0.5);")
    renderer.shaders.last_check = time.monotonic()  # as if checked a moment ago
    _texture, stats = renderer.render(depsgraph, view, "VIEWPORT", interactive=True)
    assert stats["shader_files_changed"] == []  # not yet: at most every CHECK_INTERVAL
    renderer.shaders.last_check -= shader_reload.CHECK_INTERVAL
    _texture, stats = renderer.render(depsgraph, view, "VIEWPORT", interactive=True)
    assert stats["shader_files_changed"] == ["lit_frag.glsl"] and stats["shaders_compiled"] == [LIT]
    assert shader_reload._watch_tick() is None  # no window shows a Rendered viewport: the timer ends
    shader_reload.stop_watch()
    assert not shader_reload.watch_running()


def test_unregister_stops_the_file_watch(addon):
    shader_reload.request_watch()
    assert shader_reload.watch_running()
    addon.unregister()
    try:
        assert not shader_reload.watch_running()
    finally:
        addon.register()


# The log as Blender 5.0.1 prints it on llvmpipe for a fragment body whose line 8 reads
# "out_color = vec4(f(strength)) + undefined_thing;" (captured from a real compile).
LLVMPIPE_LOG = """\
00:00.476  gpu.shader       | ERROR pyGPU_Shader FragShader: 
                            |       | 
                            |   282 |   out_color = vec4(f(strength)) + undefined_thing;
                            |       |                                   ^
                            |       | :8:35: Error: `undefined_thing' undeclared
                            |       | 
                            |       |   out_color = vec4(f(strength)) + undefined_thing;
                            |       |               ^
                            |       | :8:15: Error: operands to arithmetic operators must be numeric
                            | 
00:00.402  gpu.shader       | ERROR pyGPU_Shader Linking: 
                            |       | Error: unresolved reference to function `g'
"""


def test_log_parser_reads_blenders_format():
    items = parse_blender_log(LLVMPIPE_LOG)
    assert [(i.stage, i.row, i.column, i.message) for i in items] == [
        ("fragment", 8, 35, "`undefined_thing' undeclared"),
        ("fragment", 8, 15, "operands to arithmetic operators must be numeric"),
        ("link", None, None, "unresolved reference to function `g'")]
    assert items[0].absolute_row == 282 and items[0].source_line.strip().startswith("out_color")


# The same kind of log from Blender 4.5.17 (rows of the whole source, counted from the ruler's
# `#line 1 0`, whose lines name our rows; two errors on one row, the second at another column) and
# 4.2.23 (the driver's row printed as a row of the whole source, with an unrelated line and, here,
# one of Blender's files named from it; two messages at one place). Captured from real compiles.
LOG_4_5 = """\
ERROR (gpu.shader): pyGPU_Shader FragShader: 
      | 
  372 | shaderdemo_row 47
      |                              ^
      | Error: no function with name 'sun_lambert'
      | 
      | shaderdemo_row 47
      |                       ^
      | Error: could not implicitly convert return value to vec3, in function `broken_call'

ERROR (gpu.shader): pyGPU_Shader Linking: 
      | Error: unresolved reference to function `g'
"""
LOG_4_2 = """\
ERROR (gpu.shader): pyGPU_Shader FragShader: 
      | 
  313 |   /* Un-pre-multiply if stored multiplied, since straight alpha is expected by shaders. */
      |   ^
      | common_colormanagement_lib.glsl:20:3: Error: illegal use of reserved word `this'
      | common_colormanagement_lib.glsl:20:3: Error: syntax error, unexpected ERROR_TOK, expecting ';' or '{'
      | 
      | Error: `undeclared_thing' undeclared
"""


def test_log_parser_reads_the_4x_formats():
    items = parse_blender_log(LOG_4_5, "needle")
    assert [(i.stage, i.row, i.column, i.source_line, i.message) for i in items] == [
        ("fragment", 47, 30, None, "no function with name 'sun_lambert'"),
        ("fragment", 47, 23, None, "could not implicitly convert return value to vec3, in function `broken_call'"),
        ("link", None, None, None, "unresolved reference to function `g'")]
    items = parse_blender_log(LOG_4_2, "driver")
    assert [(i.stage, i.row, i.column, i.source_line, i.message) for i in items] == [
        ("fragment", 313, 3, None, "illegal use of reserved word `this'"),
        ("fragment", 313, 3, None, "syntax error, unexpected ERROR_TOK, expecting ';' or '{'"),
        ("fragment", None, None, None, "`undeclared_thing' undeclared")]
    # 4.5 echoing a line that is no ruler's (an error in Blender's own code): no row of ours.
    [item] = parse_blender_log(
        "ERROR (gpu.shader): pyGPU_Shader FragShader: \n      | \n  201 | float4 x = y;\n"
        "      |            ^\n      | GPU_shader_shared_utils.hh:2:12: Error: `y' undeclared\n", "needle")
    assert (item.row, item.column, item.source_line) == (None, 12, "float4 x = y;")


def test_numbered_sources_number_rows_as_each_version_reports_them():
    typedef = StageText("typedef", "struct A { float x; };\n", (("t.glsl", "t", 1), None))
    fragment = StageText("fragment", "void main()\n{\n}\n", (("f.glsl", "f", 1), ("f.glsl", "f", 2), ("f.glsl", "f", 3), None))
    texts = [typedef, fragment]
    assert shaders.numbered_sources(texts, "message") == ["#line 1\n" + typedef.text, "#line 1\n" + fragment.text]
    assert (typedef.first_row, fragment.first_row) == (1, 1)
    assert shaders.numbered_sources(texts, "driver") == ["#line 1\n" + typedef.text, "#line 3\n" + fragment.text]
    assert (typedef.first_row, fragment.first_row) == (1, 3)
    ruled, plain = shaders.numbered_sources(texts, "needle")
    ruler = "".join(f"shaderdemo_row {n}\n" for n in range(1, 7))  # every row of both texts
    assert ruled == f"#if 0\n#line 1 0\n{ruler}#endif\n#line 1 0\n" + typedef.text
    assert plain == "#line 3 0\n" + fragment.text
    # The ruler's `#line 1 0` is the first in the source (Blender 4.5 counts from the first one).
    assert (ruled + plain).find("#line 1 0") == ruled.find("#line 1 0") == len("#if 0\n")
    # Located: row 4 of the 4.x numbering is the fragment's second line.
    log = ("ERROR (gpu.shader): pyGPU_Shader FragShader: \n      | \n  372 | shaderdemo_row 4\n"
           "      | ^\n      | Error: syntax error, unexpected '{'\n")
    [problem] = locate_problems(log, texts, "needle")
    assert (problem.file, problem.line, problem.column, problem.stage) == ("f.glsl", 2, 1, "fragment")
    # Without a typedef, each stage text carries its own ruler.
    [alone] = shaders.numbered_sources([fragment], "needle")
    assert alone.startswith("#if 0\n#line 1 0\nshaderdemo_row 1\n") and "#line 1 0\nvoid main()" in alone


def test_rows_map_through_the_include_expansion(addon):
    text = glsl_source.load_glsl("lit_frag.glsl")  # lit_frag -> lighting_lib -> common_lib, shadow_lib
    assert len(text.origins) == text.count("\n")
    files = [origin[0] for origin in text.origins]
    assert files[0] == "lighting_lib.glsl" and "common_lib.glsl" in files and files[-1] == "lit_frag.glsl"
    for row, (name, _path, line) in enumerate(text.origins, start=1):  # every row is its file's line
        assert text.split("\n")[row - 1] == glsl_source.PACKAGED[name].read_text().split("\n")[line - 1]
    # A log row that Blender's echoed text contradicts is found by its text instead.
    row = next(r for r, o in enumerate(text.origins, 1) if o[0] == "lit_frag.glsl" and "out_color" in text.split("\n")[r - 1])
    log = LLVMPIPE_LOG.replace("out_color = vec4(f(strength)) + undefined_thing;", text.split("\n")[row - 1].strip())
    log = log.replace(":8:", f":{row + 3}:")
    [problem, *_rest] = locate_problems(log, [StageText("fragment", str(text), text.origins)])
    assert (problem.file, problem.line) == ("lit_frag.glsl", text.origins[row - 1][2])


def test_comment_stripping_matches_what_blender_echoes():
    assert comment_free_lines("a = b; // c\n/* x\n y */ z;\n  q  =  1 ; /* r */") == ["a = b;", "", "z;", "q = 1 ;"]


def test_a_user_copy_that_redefines_a_code_python_owns(addon, lit_sphere, shader_folder):
    # The enums' codes are Python's (glsl_source.glsl_enum), defined by the create-info ahead of our texts:
    # a copy that repeats one as it is still builds (an old copy of a file that had its own #define);
    # one that changes it is an error at its own line, and the frame keeps the last good build. The sphere
    # waves, so its variant has the wave's filler of the vertex slot, wave_lib.glsl.
    wave = lit_sphere.objects["Sphere"].shaderdemo.wave
    wave.enabled, wave.height = True, 0.05
    good, _stats = frame(addon, lit_sphere)
    insert_line(shader_folder / "wave_lib.glsl", 3, "#define WAVE_MODE_RADIAL 3")
    same, stats = frame(addon, lit_sphere)
    assert stats["shader_files_changed"] == ["wave_lib.glsl"] and stats["shader_errors"] == []
    assert np.array_equal(same, good)
    edit(shader_folder / "wave_lib.glsl", "#define WAVE_MODE_RADIAL 3", "#define WAVE_MODE_RADIAL 4")
    kept, stats = frame(addon, lit_sphere)
    assert np.array_equal(kept, good)
    located = [(e["file"], e["line"], e["stage"]) for e in stats["shader_errors"]]
    assert ("wave_lib.glsl", 3, "vertex") in located, stats["shader_errors"]
    assert any("WAVE_MODE_RADIAL" in e["message"] for e in stats["shader_errors"])
