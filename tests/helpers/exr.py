"""Blender's EXR files read with the OpenEXR library (the `OpenEXR` package, as a pipeline reads them; any
codec: ZIP, Blender's default, DWAA, ...): a multilayer file into {(view layer, pass): (H, W, C) float32
array, row 0 at the top}, per view for a multiview file; a plain RGBA EXR into one (H, W, 4) image.

Blender names a multilayer channel `<view layer>.<pass>.<channel>` (`ViewLayer.Depth.Z`) in either of
its layouts: one part per pass (`ViewLayer.Depth`, 5.0's default; a multiview file's parts are
`ViewLayer.Depth-left` with a `view` attribute) or all channels in one interleaved part (4.2 and 4.5;
5.0 with `image_settings.use_exr_interleave`), where a multiview file names its views in a `multiView`
attribute and a channel carries its view before the channel letter (`ViewLayer.Depth.right.Z`; OpenEXR's
multi-view naming lets the first view's go without: Blender 4.2 names it too, and a one-view file, one
view of a stereo pair written as individual files, names none)."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import OpenEXR

# The channel orders of Blender's passes (Combined RGBA, Depth Z, Normal XYZ, Vector XYZW, UV UVA,
# IndexOB X, ...); a set of channels not listed keeps the order of its letters in CHANNEL_LETTERS.
PASS_CHANNELS = ("RGBA", "RGB", "XYZW", "XYZ", "UVA", "UV")
CHANNEL_LETTERS = "RGBAXYZWUV"


def _stacked(planes: dict[str, np.ndarray]) -> np.ndarray:
    """(H, W, C) float32 of one pass's channel planes, in the pass's channel order."""
    letters = set(planes)
    order = next((o for o in PASS_CHANNELS if set(o) == letters), None)
    if order is None:
        order = sorted(letters, key=lambda c: (CHANNEL_LETTERS.find(c) if c in CHANNEL_LETTERS else 99, c))
    return np.stack([planes[c].astype(np.float32) for c in order], axis=-1)


def _split(name: str, layers: Iterable[str] | None) -> tuple[str, str, str]:
    """(view layer, pass, channel) of a multilayer channel name: split at the longest of `layers` the
    name starts with (so a pass name with a dot, `Shadow_Sun.001`, stays whole), else as Blender's own
    reader does (the channel after the last dot, the pass before it, the view layer the rest)."""
    head, _, channel = name.rpartition(".")
    for layer in sorted(layers or (), key=len, reverse=True):
        if head.startswith(layer + "."):
            return layer, head[len(layer) + 1:], channel
    layer, _, pass_name = head.rpartition(".")
    return layer, pass_name, channel


def read_views(path, layers: Iterable[str] | None = None) -> dict[str, dict[tuple[str, str], np.ndarray]]:
    """{view name ('' in a file without views): {(view layer, pass): (H, W, C) float32, row 0 at the
    top}} of every part, layer, pass and view of a multilayer EXR. `layers`: the view layer names, to
    split channel names whose pass holds a dot."""
    layers = list(layers) if layers is not None else None
    planes: dict[str, dict[tuple[str, str], dict[str, np.ndarray]]] = {}
    for part in OpenEXR.File(str(path), separate_channels=True).parts:
        header = part.header
        views = list(header.get("multiView", []) or [])
        for name, channel in part.channels.items():
            view = header.get("view", "")
            if views and "view" not in header:  # interleaved multiview: the view before the channel letter
                head, _, letter = name.rpartition(".")
                stem, _, named = head.rpartition(".")
                view, name = (named, f"{stem}.{letter}") if named in views else (views[0], name)
            layer, pass_name, letter = _split(name, layers)
            planes.setdefault(view, {}).setdefault((layer, pass_name), {})[letter] = channel.pixels
    return {view: {key: _stacked(p) for key, p in passes.items()} for view, passes in planes.items()}


def read_passes(path, layers: Iterable[str] | None = None,
                view: str | None = None) -> dict[tuple[str, str], np.ndarray]:
    """{(view layer, pass): (H, W, C) float32, row 0 at the top} of a multilayer EXR: its one view, or
    `view` of a multiview file."""
    views = read_views(path, layers)
    if view is None:
        if len(views) != 1:
            raise ValueError(f"{path} holds the views {sorted(views)}: say which")
        (view,) = views
    return views[view]


def layer_passes(path, layer: str, view: str | None = None) -> dict[str, np.ndarray]:
    """{pass name: (H, W, C) float32, row 0 at the top} of one view layer of a multilayer EXR."""
    return {pass_name: pixels for (owner, pass_name), pixels in read_passes(path, [layer], view).items()
            if owner == layer}


def read_image(path) -> np.ndarray:
    """(H, W, 4) RGBA float32, row 0 at the top, of a single-layer EXR (channels R, G, B, A)."""
    (part,) = OpenEXR.File(str(path), separate_channels=True).parts
    planes = {name.rpartition(".")[2]: channel.pixels for name, channel in part.channels.items()}
    if set(planes) != set("RGBA"):
        raise KeyError(f"{path}: channels {sorted(part.channels)}, not R, G, B, A")
    return _stacked(planes)


def compression(path) -> set[str]:
    """The codecs of a file's parts, as OpenEXR names them ('ZIP_COMPRESSION', 'DWAA_COMPRESSION', ...)."""
    return {part.header["compression"].name for part in OpenEXR.File(str(path)).parts}


__all__ = ["compression", "layer_passes", "read_image", "read_passes", "read_views"]
