"""The order a surface pass draws its opaque objects in: nearest first, so that the early depth test
skips the shading of what a nearer object hides (llvmpipe's does: docs/benchmarks.md, "Draw order"),
without changing a pixel.

The depth test is LESS: where two surfaces' depths are equal in float32 the first drawn stays, as in
Workbench (which draws in the depsgraph's order, benchmarks/workbench_depth.py). Only two objects whose
fragments can have the same depth can make the order show, and a fragment's depth lies within its
object's depth range: the view depths of its bounds' corners (widened by its vertex reach), through the
projection. So two objects whose ranges come closer than DEPTH_MARGIN keep the order they had (the
snapshot's, as variant_groups groups it), and the others are drawn nearest first: the greedy linear
extension of that partial order. Objects that can be drawn next are pairwise apart in depth, so the
nearest point, the centre or the farthest point of their ranges would all pick the same one.

Once a frame, from the snapshot's bounds and camera: the jitter, a thin lens's eye and its sheared
frustum leave every point's view depth as it was, so every sample draws in the same order; an object
that moves across the shutter (motion blur) is taken to reach every depth, and a camera that moves
makes every object keep its order. The other depth-tested draws keep the snapshot's order: the holdouts
and the outline hulls shade a flat colour (nothing to skip), the render passes' second draw of the
surfaces finds the depth complete (every hidden fragment fails already), and Blended objects go back to
front (effects/blended).
"""

from __future__ import annotations

import heapq
import itertools
from operator import itemgetter

import numpy as np

FRONT_TO_BACK, BACK_TO_FRONT, SNAPSHOT = "front_to_back", "back_to_front", "snapshot"
# The rule the surface passes use (benchmarks/bench_draw_order.py compares them; every one draws the same image).
DRAW_ORDER = FRONT_TO_BACK
# A pass of at most this many objects orders them across its shader variants (a shader bind wherever the
# variant changes); a larger one orders each variant's group within itself, the groups in their
# order (their objects stay together, a bind each). Measured: docs/benchmarks.md, "Draw order".
INTERLEAVE_UP_TO = 64
# Window-depth distance under which two ranges may share a float32 depth: 64 float32 steps below 1. The GPU
# computes a depth as z / w in -1..1 mapped to 0..1, so its error is a few steps of 1 at any depth.
DEPTH_MARGIN = 2.0 ** -18
MAX_CLUSTER = 1024  # objects whose ranges chain into one cluster larger than this keep their order (n^2 test)


def ordered_groups(groups: list, snapshot, plan) -> tuple[list, int]:
    """(variant, objects) groups in drawing order (DRAW_ORDER), and how many objects moved from where
    `groups` had them."""
    sequence = [(variant, ob) for variant, objects in groups for ob in objects]
    if DRAW_ORDER == SNAPSHOT or len(sequence) < 2:
        return groups, 0
    low, high = depth_ranges([ob for _, ob in sequence], snapshot, plan)
    unit = instance_units(sequence)
    if len(sequence) <= INTERLEAVE_UP_TO:
        order = units_order(low, high, unit, DRAW_ORDER)
        return consecutive(sequence[i] for i in order), int((order != np.arange(len(order))).sum())
    out, start, moved = [], 0, 0
    for variant, objects in groups:
        part = slice(start, start + len(objects))
        order = units_order(low[part], high[part], unit[part] - unit[start], DRAW_ORDER)
        out.append((variant, [objects[i] for i in order]))
        moved += int((order != np.arange(len(order))).sum())
        start += len(objects)
    return out, moved


def consecutive(pairs) -> list:
    """(variant, objects) groups of the consecutive (variant, object) pairs of one variant, in their order."""
    return [(variant, [ob for _, ob in group]) for variant, group in itertools.groupby(pairs, key=itemgetter(0))]


def instance_units(sequence) -> np.ndarray:
    """The unit of each (variant, object): a run of instances of one mesh with one variant in consecutive
    object slots, which draw/instancing.py can draw as one. The order moves units whole, so that sorting
    never cuts an instanced draw into many."""
    starts = [True] + [not (variant is before_variant and ob.entry is before.entry and ob.index == before.index + 1)
                       for (before_variant, before), (variant, ob) in zip(sequence, sequence[1:])]
    return np.cumsum(starts) - 1


def units_order(low: np.ndarray, high: np.ndarray, unit: np.ndarray, rule: str = FRONT_TO_BACK) -> np.ndarray:
    """draw_sequence of the units (each the union of its objects' ranges), each unit's objects together
    in their order: two objects whose ranges meet are in units whose ranges meet, so they keep theirs."""
    count = int(unit.max()) + 1 if len(unit) else 0
    if count == len(unit):
        return draw_sequence(low, high, rule)
    unit_low, unit_high = np.full(count, np.inf), np.full(count, -np.inf)
    np.minimum.at(unit_low, unit, low)
    np.maximum.at(unit_high, unit, high)
    rank = np.empty(count, dtype=np.intp)
    rank[draw_sequence(unit_low, unit_high, rule)] = np.arange(count)
    return np.lexsort((np.arange(len(unit)), rank[unit]))


def depth_ranges(objects, snapshot, plan) -> tuple[np.ndarray, np.ndarray]:
    """(N,) nearest and farthest window depth (0 at clip start, 1 at clip end) each object's
    fragments can have: its bounds' view depths mapped by the projection, clamped to 0..1; 0..1 for
    an object that moves across the shutter, and for all when the camera does or the projection mixes
    x or y into depth (none of Blender's do)."""
    count = len(objects)
    camera = snapshot.camera
    projection = np.asarray(camera.projection, dtype=np.float64)
    motion = snapshot.motion
    if plan.samples > 1 and motion is not None and motion.camera is not None \
            or np.any(projection[2:, :2] != 0.0):
        return np.zeros(count), np.ones(count)
    bounds = np.array([o.entry.arrays.bounds for o in objects], dtype=np.float64).reshape(-1, 2, 3)
    reach = np.array([o.vertex_reach for o in objects], dtype=np.float64).reshape(-1, 3)
    models = np.array([o.model for o in objects], dtype=np.float64).reshape(-1, 4, 4)
    # view z is affine in object space: its row through the model, over the box's centre and half sizes
    row = np.einsum("j,njk->nk", np.asarray(camera.view, dtype=np.float64)[2], models)
    centre, half = bounds.mean(axis=1), (bounds[:, 1] - bounds[:, 0]) / 2.0 + reach
    z = (row[:, :3] * centre).sum(axis=1) + row[:, 3]
    spread = (np.abs(row[:, :3]) * half).sum(axis=1)
    low, high = window_depth(z + spread, projection), window_depth(z - spread, projection)  # view z < 0 in front
    if plan.changing:
        moving = np.array([ob.index in plan.changing and ob.motion is not None for ob in objects], dtype=bool)
        low, high = np.where(moving, 0.0, low), np.where(moving, 1.0, high)
    return low, high


def window_depth(z: np.ndarray, projection: np.ndarray) -> np.ndarray:
    """The depth test's value of view z (GL's mapping), clamped to 0..1; 0 behind a perspective eye
    (the part of an object there is clipped at the near plane)."""
    clip_z = projection[2, 2] * z + projection[2, 3]
    clip_w = projection[3, 2] * z + projection[3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        depth = 0.5 * clip_z / clip_w + 0.5
    return np.clip(np.where(clip_w > 0.0, depth, 0.0), 0.0, 1.0)


def draw_sequence(low: np.ndarray, high: np.ndarray, rule: str = FRONT_TO_BACK) -> np.ndarray:
    """Indices of the ranges [low, high] in drawing order: a pair closer than DEPTH_MARGIN keeps its
    order (i before j for i < j), the others nearest first (BACK_TO_FRONT: farthest first). Ranges
    chained by overlaps form clusters, which are apart and go whole; inside a cluster, the nearest
    range whose earlier overlapping ranges are all drawn goes next."""
    count = len(low)
    if count < 2 or rule == SNAPSHOT:
        return np.arange(count)
    by_low = np.argsort(low, kind="stable")
    reach = np.maximum.accumulate(high[by_low])
    cluster = np.empty(count, dtype=np.intp)
    cluster[by_low] = np.cumsum(np.concatenate([[0], low[by_low][1:] > reach[:-1] + DEPTH_MARGIN]))
    if rule != FRONT_TO_BACK:
        cluster = cluster.max() - cluster
    order = np.lexsort((np.arange(count), cluster))  # the clusters nearest first, each in its own order
    sizes = np.bincount(cluster)
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    key = low if rule == FRONT_TO_BACK else -high
    for c in np.flatnonzero((sizes > 2) & (sizes <= MAX_CLUSTER)):  # two that meet keep their order
        part = order[starts[c]:starts[c] + sizes[c]]
        order[starts[c]:starts[c] + sizes[c]] = part[_linear_extension(low[part], high[part], key[part])]
    return order


def _linear_extension(low: np.ndarray, high: np.ndarray, key: np.ndarray) -> np.ndarray:
    """The order of one cluster: smallest key first among the ranges whose earlier overlapping ranges
    are drawn."""
    meets = (low[:, None] <= high[None, :] + DEPTH_MARGIN) & (low[None, :] <= high[:, None] + DEPTH_MARGIN)
    before = np.triu(meets, 1)  # before[i, j]: i is drawn before j
    waiting = before.sum(axis=0)
    ready = [(key[i], i) for i in np.flatnonzero(waiting == 0)]
    heapq.heapify(ready)
    order = []
    while ready:
        _, i = heapq.heappop(ready)
        order.append(i)
        after = before[i]
        waiting[after] -= 1
        for j in np.flatnonzero(after & (waiting == 0)):
            heapq.heappush(ready, (key[j], j))
    return np.array(order, dtype=np.intp)
