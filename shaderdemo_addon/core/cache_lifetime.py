"""How long a cache keeps what it no longer uses: the rule the mesh cache and the shadow maps share."""

from __future__ import annotations

import time


class ExpiresUnusedEntries:
    """A cache whose entries carry a use stamp: unused for `keep_frames` frames of this cache and
    `keep_seconds` (an object deleted, a scene no longer rendered), they are freed and named in
    `freed_this_frame`."""

    keep_frames = 8
    keep_seconds = 30.0

    def __init__(self) -> None:
        self._frame = 0
        self.freed_this_frame: list[str] = []

    def begin_frame(self) -> None:
        self._frame += 1
        self.freed_this_frame = []

    def use_stamp(self) -> tuple[int, float]:
        """(this cache's frame, monotonic seconds): what an entry used now records."""
        return self._frame, time.monotonic()

    def used_this_frame(self, stamp: tuple[int, float]) -> bool:
        return stamp[0] == self._frame

    def unused_long_enough(self, stamp: tuple[int, float], now: float) -> bool:
        return self._frame - stamp[0] >= self.keep_frames and now - stamp[1] >= self.keep_seconds
