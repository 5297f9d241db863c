"""Writing images and contact sheets with Blender's own image and font code (no extra packages)."""

from __future__ import annotations

from pathlib import Path

import blf
import bpy
import gpu
import numpy as np
from mathutils import Matrix


def save_png(pixels: np.ndarray, path: str | Path, scene) -> None:
    """Save an (H, W, 4) linear float image, row 0 at the top, through the scene's view transform."""
    height, width = pixels.shape[:2]
    image = bpy.data.images.new(".shaderdemo_save", width, height, alpha=True, float_buffer=True)
    try:
        image.pixels.foreach_set(np.ascontiguousarray(pixels[::-1], dtype=np.float32).ravel())
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        settings = scene.render.image_settings
        previous = (settings.file_format, settings.color_mode, settings.color_depth)
        settings.file_format, settings.color_mode, settings.color_depth = "PNG", "RGBA", "8"
        try:
            image.save_render(str(path), scene=scene)
        finally:
            settings.file_format, settings.color_mode, settings.color_depth = previous
    finally:
        bpy.data.images.remove(image)


def text_mask(text: str, width: int, height: int, size: int = 16) -> np.ndarray:
    """(H, W) coverage in [0, 1] of `text` drawn with Blender's UI font, row 0 at the top."""
    offscreen = gpu.types.GPUOffScreen(width, height, format="RGBA32F")
    try:
        with offscreen.bind():
            framebuffer = gpu.state.active_framebuffer_get()
            framebuffer.clear(color=(0.0, 0.0, 0.0, 0.0))
            with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
                gpu.matrix.load_matrix(Matrix.Identity(4))
                gpu.matrix.load_projection_matrix(Matrix.Identity(4))
                gpu.matrix.translate((-1.0, -1.0))
                gpu.matrix.scale((2.0 / width, 2.0 / height))
                blf.size(0, size)
                blf.color(0, 1.0, 1.0, 1.0, 1.0)
                blf.position(0, 6, (height - size) // 2 + 2, 0)
                blf.draw(0, text)
            buffer = gpu.types.Buffer("FLOAT", width * height * 4)
            framebuffer.read_color(0, 0, width, height, 4, 0, "FLOAT", data=buffer)
    finally:
        offscreen.free()
    rgba = np.frombuffer(buffer, dtype=np.float32).reshape(height, width, 4)
    return np.clip(rgba[::-1, :, 0], 0.0, 1.0)


def contact_sheet(tiles: list[tuple[str, np.ndarray]], columns: int = 4, label_height: int = 28) -> np.ndarray:
    """Tiles side by side, each with its label underneath, on a dark grey sheet."""
    tile_h = max(t.shape[0] for _, t in tiles)
    tile_w = max(t.shape[1] for _, t in tiles)
    columns = max(1, min(columns, len(tiles)))
    rows = (len(tiles) + columns - 1) // columns
    cell_h = tile_h + label_height
    sheet = np.zeros((rows * cell_h, columns * tile_w, 4), np.float32)
    sheet[..., :3] = 0.01
    sheet[..., 3] = 1.0
    for index, (label, tile) in enumerate(tiles):
        top, left = (index // columns) * cell_h, (index % columns) * tile_w
        h, w = tile.shape[:2]
        sheet[top:top + h, left:left + w, :3] = tile[..., :3]
        mask = text_mask(label, tile_w, label_height)
        sheet[top + tile_h:top + cell_h, left:left + tile_w, :3] += mask[..., None] * 0.9
    return sheet
