"""Welding in numpy: which points (corners, vertices) are at one position, and the normals summed
over them. Plain numpy (no bpy): the smooth tessellation's shape normals and the outline hull
(effects/outline/hull.py) are made from it."""

from __future__ import annotations

import numpy as np


def coincident_groups(points: np.ndarray, step: float, labels=None) -> tuple[np.ndarray, np.ndarray]:
    """(first point of each group, group of each point): points that round to the same cell of a
    grid of `step` are one; integer `labels` keep points with different labels apart.

    Groups are numbered in lexicographic order of (label, x, y, z) cell, as np.unique(axis=0)
    would, but sorted as one int64 per point when the cells span under 2^21 per axis (the
    usual case: a 1e-6 step of the object's size), else with one stable lexsort."""
    keys = np.round(points.astype(np.float64) / step).astype(np.int64)
    if labels is not None:
        keys = np.column_stack([np.asarray(labels, dtype=np.int64), keys])
    if len(keys) == 0:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    keys -= keys.min(axis=0)
    if keys.shape[1] == 3 and keys.max() < 1 << 21:
        packed = (keys[:, 0] << 42) | (keys[:, 1] << 21) | keys[:, 2]
        order = np.argsort(packed, kind="stable")
        ordered = packed[order]
        starts = np.empty(len(keys), bool)
        starts[0] = True
        starts[1:] = ordered[1:] != ordered[:-1]
    else:
        order = np.lexsort(keys.T[::-1])  # the last key given is the primary one
        ordered = keys[order]
        starts = np.empty(len(keys), bool)
        starts[0] = True
        starts[1:] = (ordered[1:] != ordered[:-1]).any(axis=1)
    group = np.empty(len(keys), np.int64)
    group[order] = np.cumsum(starts) - 1
    return order[starts], group  # a stable sort: each group's first index is its smallest


def weld_corners(normals: np.ndarray, bounds: np.ndarray, vertex_positions: np.ndarray,
                 corner_vertices: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(group of each corner, unit corner normals). Corners are welded through their vertices:
    the vertices (6x fewer than corners on a triangle mesh) are grouped by position, and each
    corner takes its vertex's group."""
    if len(normals) == 0:
        return np.zeros(0, np.int64), np.zeros((0, 3), np.float32)
    # Positions closer than 1e-6 of the object's size are "the same" (split vertices, seams).
    _first, vertex_group = coincident_groups(vertex_positions, max(float(np.abs(bounds).max()), 1e-12) * 1e-6)
    unit = (normals / np.maximum(np.sqrt(np.einsum("ij,ij->i", normals, normals)), 1e-20)[:, None]).astype(np.float32)
    return vertex_group[corner_vertices], unit


def group_sums(group: np.ndarray, vectors: np.ndarray, count: int) -> tuple[np.ndarray, np.ndarray]:
    """(unit sum of `vectors` per group, whether they cancel: opposite normals, a sheet's two sides)."""
    sums = np.stack([np.bincount(group, weights=vectors[:, axis], minlength=count) for axis in range(3)], axis=1)
    length = np.sqrt(np.einsum("ij,ij->i", sums, sums))
    return (sums / np.maximum(length, 1e-20)[:, None]).astype(np.float32), length <= 1e-6


def normalised_group_sums(group: np.ndarray, vectors: np.ndarray, fallback: np.ndarray) -> np.ndarray:
    """Per corner: the unit sum of `vectors` over its group, or `fallback` where they cancel."""
    if len(group) == 0:
        return np.zeros((0, 3), np.float32)
    sums, cancelled = group_sums(group, vectors, int(group.max()) + 1)
    result, cancelled = sums[group], cancelled[group]
    result[cancelled] = fallback[cancelled]
    return result


def smooth_corner_normals(group: np.ndarray, unit: np.ndarray) -> np.ndarray:
    """(corners, 3) unit normals averaged over every corner of a group (the shape normals of smooth
    tessellation); a corner whose group's normals cancel keeps its own."""
    return normalised_group_sums(group, unit, unit)
