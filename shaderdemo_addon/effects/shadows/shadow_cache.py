"""The shadow maps kept across frames: a light's depth texture is drawn again only when what it shows
changed, and a sun's cascades fitted again only when what they depend on did."""

from __future__ import annotations

import time

import gpu

from ...core.cache_lifetime import ExpiresUnusedEntries

DEPTH_FORMAT = "DEPTH_COMPONENT32F"


class ShadowCache(ExpiresUnusedEntries):
    stat_name = "shadow_maps"  # its count in the stats' `cached`

    """Depth textures kept across frames and render paths, keyed by (scene, light, slot): a map is
    re-rendered only when what it shows changed. Unused maps (a deleted light, a scene no longer
    rendered) go after a while (ExpiresUnusedEntries)."""

    def __init__(self) -> None:
        super().__init__()
        self._maps: dict[tuple, list] = {}  # (scene, light, slot) -> [content key, texture, use stamp, name]
        self._fits: dict[tuple, tuple] = {}  # (scene, light) -> (what the fit depends on, the sun's cascades)

    def fit(self, key: tuple, depends_on: bytes, fit):
        """A sun's cascades: the last frame's when nothing they depend on changed (a still camera
        fits nothing), else fit() again."""
        cached = self._fits.get(key)
        if cached is not None and cached[0] == depends_on:
            return cached[1]
        fits = fit()
        self._fits[key] = (depends_on, fits)
        return fits

    def texture(self, key: tuple, content: tuple, size: tuple[int, int], name: str):
        """(depth texture of `size`, whether it must be rendered this frame)."""
        cached = self._maps.get(key)
        if cached is not None and cached[0] == content:
            cached[2] = self.use_stamp()
            return cached[1], False
        if cached is not None and (cached[1].width, cached[1].height) == tuple(size):
            texture = cached[1]  # same size, new content: draw into it again
        else:
            texture = gpu.types.GPUTexture(tuple(size), format=DEPTH_FORMAT)
        self._maps[key] = [content, texture, self.use_stamp(), name]
        return texture, True

    def end_frame(self) -> None:
        now = time.monotonic()
        for key, (_content, _texture, stamp, name) in list(self._maps.items()):
            if self.unused_long_enough(stamp, now):
                del self._maps[key]
                self._fits.pop(key[:2], None)
                self.freed_this_frame.append(f"shadow map of {name}")

    def __len__(self) -> int:
        return len(self._maps)

    def clear(self) -> None:
        self._maps.clear()
        self._fits.clear()
