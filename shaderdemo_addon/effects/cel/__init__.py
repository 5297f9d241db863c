"""Cel (toon) shading: Lambert from the scene's lights, summed, clamped and quantised into bands.

Its own shader and pass ("cel_objects"), so a scene without cel objects compiles and runs
nothing of it. GLSL: cel_frag.glsl (+ lit_vert.glsl, lighting_lib.glsl).
"""

from __future__ import annotations

import gpu
import numpy as np

from ...draw.frame_graph import RenderPass
from ..lit import optional_uniform_int, surface_pass
from ..lit.surface_variants import SurfaceFamily

MAX_CEL_BANDS = 8
ORIGINAL_THRESHOLDS = (0.95, 0.5, 0.05)
ORIGINAL_FACTORS = (1.0, 0.7, 0.35, 0.2)


SURFACE_FAMILY = SurfaceFamily(
    "cel", "cel_frag.glsl",
    (("INT", "cel_band_count"), ("INT", "cel_soft"), ("FLOAT", "cel_thresholds", MAX_CEL_BANDS),
     ("FLOAT", "cel_factors", MAX_CEL_BANDS)),
    defines=(("MAX_CEL_BANDS", str(MAX_CEL_BANDS)),))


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
    return [surface_pass("cel_objects", SURFACE_FAMILY, objects, object_uniforms, snapshot, plan)]


def object_uniforms(shader, ob) -> None:
    thresholds, factors = bands(ob.values)
    padded_thresholds = np.zeros(MAX_CEL_BANDS)
    padded_thresholds[:len(thresholds)] = thresholds
    padded_factors = np.zeros(MAX_CEL_BANDS)
    padded_factors[:len(factors)] = factors
    # each may be compiled out: cel_soft where the light is constant (no lights), any of them in a render-pass
    # draw that needs no band (effects/render_passes)
    optional_uniform_int(shader, "cel_band_count", len(factors))
    optional_uniform_int(shader, "cel_soft", int(ob.values.cel.soft_edges))
    for name, values in (("cel_thresholds", padded_thresholds), ("cel_factors", padded_factors)):
        # uniform_float takes at most 16 values of fixed shapes: arrays go through uniform_vector_float
        buffer = gpu.types.Buffer("FLOAT", MAX_CEL_BANDS, values.tolist())
        try:
            shader.uniform_vector_float(shader.uniform_from_name(name), buffer, 1, MAX_CEL_BANDS)
        except ValueError:  # compiled out (above)
            pass


def cel_reference(intensity: np.ndarray, thresholds, factors) -> np.ndarray:
    """float64 band factor for each intensity (hard rule: first threshold it exceeds, `>`)."""
    intensity = np.asarray(intensity, dtype=np.float64)
    result = np.full(intensity.shape, float(factors[-1]))
    for threshold, factor in zip(thresholds[::-1], factors[:-1][::-1]):  # lowest first; higher overwrite
        result = np.where(intensity > threshold, factor, result)
    return result
