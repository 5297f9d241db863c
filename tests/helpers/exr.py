"""Read an uncompressed OpenEXR file (single- or multi-part, as Blender writes multilayer EXRs with
`exr_codec = 'NONE'`) into numpy: every channel of every part, no OpenEXR package needed (it is not
on this machine's package index). Layout per the OpenEXR file format: magic, version flags, headers
(attributes name/type/size/value), offset tables, scanline chunks of channels in header order."""

from __future__ import annotations

import struct

import numpy as np

MULTIPART = 0x1000
PIXEL_TYPES = {0: np.uint32, 1: np.float16, 2: np.float32}


def _headers(data: bytes, pos: int, multipart: bool) -> tuple[list[dict], int]:
    headers = []
    while True:
        header = {}
        while data[pos] != 0:
            end = data.index(b"\0", pos)
            name = data[pos:end].decode()
            type_end = data.index(b"\0", end + 1)
            kind = data[end + 1:type_end].decode()
            (size,) = struct.unpack_from("<i", data, type_end + 1)
            value = data[type_end + 5:type_end + 5 + size]
            header[name] = (kind, value)
            pos = type_end + 5 + size
        pos += 1  # the header's terminating zero
        headers.append(header)
        if not multipart or data[pos] == 0:
            return headers, pos + (1 if multipart else 0)


def _channels(value: bytes) -> list[tuple[str, int]]:
    out, pos = [], 0
    while value[pos] != 0:
        end = value.index(b"\0", pos)
        (pixel_type,) = struct.unpack_from("<i", value, end + 1)
        out.append((value[pos:end].decode(), pixel_type))
        pos = end + 1 + 16
    return out


def read_exr(path) -> dict[str, np.ndarray]:
    """{'<part name>/<channel>' (just '<channel>' in a single-part file): (H, W) array, row 0 at the top}."""
    data = open(path, "rb").read()
    if data[:4] != b"\x76\x2f\x31\x01":
        raise ValueError(f"{path} is not an OpenEXR file")
    (flags,) = struct.unpack_from("<I", data, 4)
    multipart = bool(flags & MULTIPART)
    headers, pos = _headers(data, 8, multipart)
    parts = []
    for header in headers:
        if header["compression"][1][0] != 0:
            raise ValueError(f"{path}: compressed; write it with image_settings.exr_codec = 'NONE'")
        x0, y0, x1, y1 = struct.unpack("<4i", header["dataWindow"][1])
        width, height = x1 - x0 + 1, y1 - y0 + 1
        chunks = struct.unpack("<i", header["chunkCount"][1])[0] if "chunkCount" in header else height
        name = header["name"][1].decode().rstrip("\0") if "name" in header else ""
        parts.append((name, _channels(header["channels"][1]), width, height, y0, chunks))
    out = {}
    for name, channels, width, height, y0, chunks in parts:
        offsets = struct.unpack_from(f"<{chunks}Q", data, pos)
        pos += 8 * chunks
        planes = {c: np.zeros((height, width), np.float32) for c, _ in channels}
        for offset in offsets:
            at = offset + (4 if multipart else 0)
            y, size = struct.unpack_from("<ii", data, at)
            rows = data[at + 8:at + 8 + size]
            lines = size // sum(width * np.dtype(PIXEL_TYPES[t]).itemsize for _, t in channels)
            cursor = 0
            for line in range(lines):
                for channel, pixel_type in channels:
                    dtype = np.dtype(PIXEL_TYPES[pixel_type])
                    planes[channel][y - y0 + line] = np.frombuffer(rows, dtype, width, cursor)
                    cursor += width * dtype.itemsize
        for channel, plane in planes.items():
            out[f"{name}/{channel}" if name else channel] = plane
    return out


def layer_image(channels: dict[str, np.ndarray], prefix: str) -> np.ndarray:
    """(H, W, 4) RGBA of the channels whose name (part name and channel) ends in `prefix` + R/G/B/A,
    e.g. prefix 'A.Combined.' for view layer A's Combined pass."""
    found = {}
    for key, plane in channels.items():
        channel = key.split("/")[-1]
        if channel.startswith(prefix) and channel[len(prefix):] in "RGBA" and len(channel) == len(prefix) + 1:
            found[channel[-1]] = plane
    if set(found) != set("RGBA"):
        raise KeyError(f"no RGBA channels '{prefix}R/G/B/A' among {sorted(channels)}")
    return np.stack([found[c] for c in "RGBA"], axis=-1)


def passes_of(channels: dict, layer: str = "ViewLayer") -> dict[str, np.ndarray]:
    """{pass name: (H, W, channels) float32, row 0 at the top} of one view layer of a read EXR."""
    planes: dict[str, dict[str, np.ndarray]] = {}
    for key, plane in channels.items():
        name = key.split("/")[-1]
        if not name.startswith(layer + "."):
            continue
        pass_name, _, channel = name[len(layer) + 1:].rpartition(".")
        planes.setdefault(pass_name, {})[channel] = plane
    order = "RGBAXYZUVW"
    return {name: np.stack([c[k] for k in sorted(c, key=order.index)], axis=-1) for name, c in planes.items()}
