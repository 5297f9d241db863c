"""Freed heap memory handed back to the system after a frame that freed much of it: a mesh's
extraction and its dropped CPU arrays leave tens of megabytes freed but resident in the C heap
(glibc keeps them for reuse: 55 MB of a 1 M-triangle scene, benchmarks/bench_peers.py --memory).
glibc's malloc_trim (Linux) returns them, in 0.3 ms; elsewhere there is no such call and nothing is done."""

from __future__ import annotations

import ctypes

_TRIM = []  # [the C function or None], looked up once


def _malloc_trim():
    if not _TRIM:
        try:
            _TRIM.append(ctypes.CDLL(None).malloc_trim)
        except (OSError, AttributeError, TypeError):  # not glibc (macOS, Windows, musl)
            _TRIM.append(None)
    return _TRIM[0]


def release_freed_memory() -> bool:
    """Return the C heap's free pages to the system; False where the platform cannot."""
    trim = _malloc_trim()
    if trim is None:
        return False
    trim(0)
    return True
