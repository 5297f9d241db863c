"""Cel (toon) shading: Lambert from the scene's lights, summed, clamped and quantised into bands.

Its own shader and pass ("cel_objects"), so a scene without cel objects compiles and runs
nothing of it. GLSL: cel_frag.glsl (+ lit_vert.glsl, lighting_lib.glsl).
"""

from __future__ import annotations

import numpy as np

from ...draw.frame_graph import RenderPass
from ..lit import surface_pass
from ..lit.surface_variants import SurfaceFamily

MAX_CEL_BANDS = 8
ORIGINAL_THRESHOLDS = (0.95, 0.5, 0.05)
ORIGINAL_FACTORS = (1.0, 0.7, 0.35, 0.2)


SURFACE_FAMILY = SurfaceFamily("cel", "cel_frag.glsl", defines=(("MAX_CEL_BANDS", str(MAX_CEL_BANDS)),))
# ObjectData: thresholds and factors, four a vec4 (cel_lib.glsl: CEL_THRESHOLD, CEL_FACTOR); cel_bands x the
# band count, y soft edges (1/0). In the object block, not push constants: the family's would reach 124 of
# the 128 bytes Blender guarantees.
OBJECT_DATA = (("VEC4", "cel_thresholds", MAX_CEL_BANDS // 4), ("VEC4", "cel_factors", MAX_CEL_BANDS // 4),
               ("VEC4", "cel_bands"))


def bands(settings) -> tuple[np.ndarray, np.ndarray]:
    """(thresholds, factors) of an object's bands: count - 1 thresholds sorted high to low,
    each with the factor of the band above it, and the factor of the lowest band last."""
    count = settings.cel.band_count  # 1..MAX_CEL_BANDS (the property's limits, kept by the boundary)
    thresholds = np.array(settings.cel.thresholds[:count - 1], dtype=np.float64)
    factors = np.array(settings.cel.factors[:count], dtype=np.float64)
    order = np.argsort(-thresholds, kind="stable")
    return thresholds[order], np.concatenate([factors[:-1][order], factors[-1:]])


def passes(snapshot, plan, graph) -> list[RenderPass]:
    objects = [o for o in snapshot.objects if o.shading_model == "CEL" and o.entry.arrays.triangle_count]
    if not objects:
        return []
    return [surface_pass("cel_objects", SURFACE_FAMILY, objects, snapshot, plan)]


def object_data(ob) -> np.ndarray:
    """cel_thresholds, cel_factors (padded with zeros to MAX_CEL_BANDS) and cel_bands of a Cel object;
    zeros for the others, which do not read them."""
    if ob.shading_model != "CEL":
        return np.zeros(2 * MAX_CEL_BANDS + 4)
    thresholds, factors = bands(ob.values)
    return cel_block(thresholds, factors, ob.values.cel.soft_edges)


def cel_block(thresholds, factors, soft: bool) -> np.ndarray:
    block = np.zeros(2 * MAX_CEL_BANDS + 4)
    block[:len(thresholds)] = thresholds
    block[MAX_CEL_BANDS:MAX_CEL_BANDS + len(factors)] = factors
    block[2 * MAX_CEL_BANDS:2 * MAX_CEL_BANDS + 2] = [len(factors), float(soft)]
    return block


def cel_reference(intensity: np.ndarray, thresholds, factors) -> np.ndarray:
    """float64 band factor for each intensity (hard rule: first threshold it exceeds, `>`)."""
    intensity = np.asarray(intensity, dtype=np.float64)
    result = np.full(intensity.shape, float(factors[-1]))
    for threshold, factor in zip(thresholds[::-1], factors[:-1][::-1]):  # lowest first; higher overwrite
        result = np.where(intensity > threshold, factor, result)
    return result
