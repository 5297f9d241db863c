"""Every render pass in the EXR codecs pipelines use, read back with the OpenEXR library (tests/helpers/exr.py):
ZIP (Blender's default) holds the same numbers as an uncompressed file of the same render, in both of
Blender's multilayer layouts; DWAA and DWAB (lossy) keep every data channel exact and the colour
channels within the codec's error; a multiview file holds each view as the individual files do.

The second file of a render is written from the same Render Result (`Image.save_render` with the scene's
output settings, what F12's write_still calls), so the codecs are compared on one render. Which channels
DWA compresses lossily is OpenEXR's rule, by the channel's last name: R, G, B and Y (as luminance; BY and
RY too, unused here) go through its DCT, A through RLE, every other channel through zlib. So Depth.Z,
Mist.Z, the indices, Cel Band, the alphas and Normal/Position X and Z stay exact, and Normal.Y and
Position.Y are as lossy as a colour (checked here: a pipeline writing data passes as DWAA loses them)."""

from __future__ import annotations

import bpy
import numpy as np
import pytest
from helpers.exr import compression, read_passes, read_views
from helpers.pass_scenes import every_pass_scene, expected_passes
from helpers.renders import f12, multilayer_exr
from helpers.stereo import stereo_scene


LOSSY_IN_DWA = set("RGBY")  # OpenEXR's DWA classifier: these channel names go through its DCT
# DWA quantises 8x8 DCT blocks of the values mapped through its perceptual curve (x^(1/2.2) up to 1,
# 1 + ln(x)/2.2 above) and gives no per-pixel bound. Measured on this scene at Blender's default (quality
# 90 on 5.0; 4.2 and 4.5 have no setting and write the same numbers): at most 0.016, 1.4e-3 on average, in
# that space (hard cel and outline edges are the worst); the tolerances leave about 2.5x and 2x.
DWA_MAX, DWA_MEAN = 0.04, 3e-3
INTERLEAVE = "use_exr_interleave" in bpy.types.ImageFormatSettings.bl_rna.properties
# 5.0 writes one part per pass, or (use_exr_interleave) the single interleaved part 4.2 and 4.5 write.
LAYOUTS = ["parts", "interleaved"] if INTERLEAVE else ["interleaved"]


def perceptual(x: np.ndarray) -> np.ndarray:
    """DWA's perceptual curve (OpenEXR's dwaLookups), odd in x."""
    a = np.abs(x.astype(np.float64))
    return np.sign(x) * np.where(a <= 1.0, a ** (1 / 2.2), 1.0 + np.log(np.maximum(a, 1.0)) / 2.2)


def write_again(scene, path, codec: str) -> None:
    """The last render's Render Result written again with `codec` (the scene's other output settings)."""
    settings = scene.render.image_settings
    settings.exr_codec, settings.quality = codec, 90  # 5.0's DWA level (its default); 4.2 and 4.5 have none
    bpy.data.images["Render Result"].save_render(str(path), scene=scene)


def render_every_pass(scene, tmp_path, layout: str) -> tuple[dict, dict]:
    """F12 of every_pass_scene to a ZIP multilayer EXR: (its passes, the channel letters of each)."""
    layer = every_pass_scene(scene)
    multilayer_exr(scene, tmp_path / "zip.exr")
    if INTERLEAVE:
        scene.render.image_settings.use_exr_interleave = layout == "interleaved"
    f12(scene, layer, write_still=True)
    expected = expected_passes(scene)
    assert compression(tmp_path / "zip.exr") == {"ZIP_COMPRESSION"}
    layers = [layer.name for layer in scene.view_layers]
    return read_passes(tmp_path / "zip.exr", layers), expected


@pytest.mark.parametrize("layout", LAYOUTS)
def test_zip_holds_the_numbers_of_an_uncompressed_file(addon, scene, tmp_path, layout):
    zipped, expected = render_every_pass(scene, tmp_path, layout)
    assert {key: pixels.shape[-1] for key, pixels in zipped.items()} == \
        {key: len(letters) for key, letters in expected.items()}  # every layer and pass by Blender's names
    assert ("ViewLayer", "Shadow_Key.001") in zipped and ("Second.Layer", "Normal") in zipped
    write_again(scene, tmp_path / "none.exr", "NONE")
    assert compression(tmp_path / "none.exr") == {"NO_COMPRESSION"}
    plain = read_passes(tmp_path / "none.exr", [layer.name for layer in scene.view_layers])
    assert set(plain) == set(zipped)
    for key, pixels in zipped.items():
        assert pixels.dtype == np.float32 and np.array_equal(pixels, plain[key]), key
    for name in ("Depth", "Normal", "IndexOB", "Outline", "Cel Band", "Pre-Blur", "Combined_key", "Shadow_Key.001"):
        assert np.ptp(zipped["ViewLayer", name]) > 0, name  # not an empty pass: the comparison sees numbers


@pytest.mark.parametrize("codec", ["DWAA", "DWAB"])
def test_dwa_keeps_data_channels_exact_and_colour_within_its_error(addon, scene, tmp_path, codec):
    zipped, expected = render_every_pass(scene, tmp_path, LAYOUTS[0])
    write_again(scene, tmp_path / "dwa.exr", codec)
    assert compression(tmp_path / "dwa.exr") == {f"{codec}_COMPRESSION"}
    lossy = read_passes(tmp_path / "dwa.exr", [layer.name for layer in scene.view_layers])
    assert set(lossy) == set(zipped)
    changed = set()
    for key, letters in expected.items():
        for index, letter in enumerate(letters):
            exact, read = zipped[key][..., index], lossy[key][..., index]
            where = f"{key[0]}.{key[1]}.{letter}"
            if letter not in LOSSY_IN_DWA:
                assert np.array_equal(exact, read), where
                continue
            error = np.abs(perceptual(read) - perceptual(exact))
            assert error.max() <= DWA_MAX and error.mean() <= DWA_MEAN, (where, error.max(), error.mean())
            if error.max() > 0:
                changed.add(where)
    # The lossy path was taken (the comparison reads DWA's numbers), on colour and on the Y of data passes.
    assert {"ViewLayer.Combined.R", "ViewLayer.Normal.Y", "Second.Layer.Position.Y"} <= changed


@pytest.mark.parametrize("layout", LAYOUTS)
def test_a_multiview_file_holds_each_view_as_the_individual_files_do(addon, scene, tmp_path, layout):
    stereo_scene(scene, "PARALLEL")
    layer = scene.view_layers[0]
    layer.use_pass_z = layer.use_pass_normal = True
    settings = scene.render.image_settings
    for views_format, name in (("MULTIVIEW", "both.exr"), ("INDIVIDUAL", "each.exr")):
        multilayer_exr(scene, tmp_path / name)
        settings.views_format = views_format
        if INTERLEAVE:
            settings.use_exr_interleave = layout == "interleaved"
        f12(scene, layer, write_still=True)
    both = read_views(tmp_path / "both.exr")
    assert set(both) == {"left", "right"}
    for view, suffix in (("left", "L"), ("right", "R")):
        each = read_passes(tmp_path / f"each_{suffix}.exr")
        assert set(each) == set(both[view]) == {("ViewLayer", "Combined"), ("ViewLayer", "Depth"),
                                                 ("ViewLayer", "Normal")}
        for key, pixels in each.items():
            assert np.array_equal(pixels, both[view][key]), (view, key)
    assert not np.array_equal(both["left"]["ViewLayer", "Depth"], both["right"]["ViewLayer", "Depth"])
