"""Stability fuzzing: the shared GLSL functions on hypothesis-made inputs (zeros, denormals, huge
and tiny magnitudes, values on thresholds, UI limits) against the float64 references.

No NaN or Inf ever; agreement within 1e-4 (absolute, or relative to the reference's magnitude)
wherever the reference is finite and the input is not within float32 rounding of a hard edge.
CI runs a bounded profile; `HYPOTHESIS_PROFILE=long` runs 20x more examples locally.
"""

from __future__ import annotations

import math
import os
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from helpers import gpu_probe
from helpers.scenes import ortho_pixel_centres
from shaderdemo_addon.effects import cel, local_lights
from shaderdemo_addon.effects.shadows import linear_depth_reference

settings.register_profile("ci", max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("long", max_examples=500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

SPECIAL = [0.0, -0.0, 1e-45, -1e-45, 1e-38, 1e-30, 1e-6, 0.05, 0.5, 0.95, 1.0, 2.0, 3.0, 1e6, 1e30, 3e38, -1.0, -1e30]
ROWS = 128


def f32(value: float) -> float:
    return float(np.float32(value))


def values(low=-3.4e38, high=3.4e38):
    """Finite float32 values in [low, high], often one of the special ones."""
    low, high = f32(low), f32(high)
    special = sorted({f32(v) for v in SPECIAL if low <= f32(v) <= high})
    return st.one_of(st.sampled_from(special), st.floats(low, high, width=32, allow_nan=False, allow_infinity=False))


def column(low=-3.4e38, high=3.4e38):
    return arrays(np.float32, ROWS, elements=values(low, high))


def flush_denormals(x: np.ndarray) -> np.ndarray:
    return np.where(np.abs(x) < np.finfo(np.float32).tiny, 0.0, x)


@pytest.fixture(scope="module")
def gpu_ready(addon):
    yield addon
    gpu_probe.release()


@given(d=column(0.0), light_range=st.one_of(column(0.0, 1e30), st.just(np.full(ROWS, -1.0, np.float32))), one_minus_cos=column(0.0, 2.0), half=column(0.0, 2.0),
       blend=column(0.0, 2.0), falloff=st.sampled_from([0.0, 1.0]), radius=column(1e-3, 1e6),
       normal=arrays(np.float32, (ROWS, 3), elements=values(-1e30, 1e30)),
       near=column(1e-5, 1e4), depth_window=column(0.0, 1.0))
@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
def test_shared_glsl_functions_stay_finite_and_match_float64(gpu_ready, d, light_range, one_minus_cos, half, blend,
                                                              falloff, radius, normal, near, depth_window):
    far = (near.astype(np.float64) * 1e3 + 1.0).astype(np.float32)
    for perspective in (0.0, 1.0):
        a = np.column_stack([d, light_range, one_minus_cos, half])
        b = np.column_stack([blend, np.full(ROWS, falloff, np.float32), radius, normal[:, 0]])
        c = np.column_stack([near, far, np.full(ROWS, perspective, np.float32), depth_window])
        c[:, 0], c[:, 1] = near, far
        b[:, 3] = normal[:, 0]
        thresholds, factors = np.array(cel.ORIGINAL_THRESHOLDS), np.array(cel.ORIGINAL_FACTORS)
        # the probe's safe_normalize input is (b.w, c.x, c.y): reuse columns as the "normal"
        first, second = gpu_probe.run(a, b, c, thresholds, factors)
        assert np.isfinite(first).all() and np.isfinite(second).all()

        # GPUs may flush denormal inputs to zero (llvmpipe does): so does the reference
        a64, b64, c64 = (flush_denormals(x.astype(np.float64)) for x in (a, b, c))
        expected_range = np.array([local_lights.range_falloff(np.array([x]), r)[0] for x, r in zip(a64[:, 0], a64[:, 1])])
        expected_cone = np.array([local_lights.spot_cone(np.array([x]), h, w)[0]
                                  for x, h, w in zip(a64[:, 2], a64[:, 3], b64[:, 0])])
        expected_attenuation = np.array([local_lights.attenuation(np.array([x]), SimpleNamespace(
            falloff="ORIGINAL" if b64[i, 1] < 0.5 else "INVERSE_SQUARE", range=a64[i, 1], radius=b64[i, 2]))[0]
            for i, x in enumerate(a64[:, 0])])
        expected_depth = linear_depth_reference(c64[:, 3], c64[:, 0], c64[:, 1], perspective > 0.5)
        expected_cel = cel.cel_reference(a64[:, 0], thresholds, factors)
        vector = np.column_stack([b64[:, 3], c64[:, 0], c64[:, 1]])
        expected_unit = local_lights._normalize(vector, np.array([0.0, 0.0, 1.0]))

        # hard edges: inputs within float32 rounding of a threshold may land on either side
        near_cone_edge = (np.abs(a64[:, 2] - a64[:, 3]) <= 1e-6 * np.maximum(a64[:, 3], 1e-30)) | (b64[:, 0] < 1e-6)
        near_cel_edge = np.min(np.abs(a64[:, [0]] - thresholds[None]), axis=1) < 1e-6
        checks = [
            ("range_falloff", first[:, 0], expected_range, np.zeros(ROWS, bool)),
            ("spot_cone", first[:, 1], expected_cone, near_cone_edge),
            ("local_attenuation", first[:, 2], expected_attenuation, np.zeros(ROWS, bool)),
            ("shadow_linear_depth", first[:, 3], expected_depth, np.zeros(ROWS, bool)),
            ("safe_normalize", second[:, :3], expected_unit, np.zeros(ROWS, bool)),
            ("cel_factor", second[:, 3], expected_cel, near_cel_edge),
        ]
        for name, got, expected, skip in checks:
            finite = np.isfinite(expected).reshape(len(expected), -1).all(axis=1) & ~skip
            scale = np.maximum(np.abs(expected), 1.0)
            error = (np.abs(got - expected) / scale).reshape(len(expected), -1).max(axis=1)
            bad = finite & (error > 1e-4)
            assert not bad.any(), f"{name}: inputs {a[bad][:3]}, {b[bad][:3]}, {c[bad][:3]}: got {got[bad][:3]}, " \
                                  f"expected {expected[bad][:3]}"


@given(weights_sigma=st.one_of(st.sampled_from([0.0, 1e-45, 1e-3, 0.5, 3.0, 1e6, 3e38]),
                               st.floats(0.0, 1e30, allow_nan=False)),
       taps=st.sampled_from([5, 9, 13, 25]), linear=st.booleans())
def test_blur_weights_are_finite_and_normalised(weights_sigma, taps, linear):
    from shaderdemo_addon.effects import blur

    rows = blur.shader_taps(taps, weights_sigma, linear)
    assert np.isfinite(rows).all()
    assert rows[0, 1] + 2 * rows[1:, 1].sum() == pytest.approx(1.0, abs=1e-9)


@given(height=values(-10.0, 10.0), wavelength=values(1e-3, 1e6), phase=values(0.0, 6.2832),
       mode=st.sampled_from([0, 1, 2, 3]),
       points=arrays(np.float32, (64, 3), elements=values(-1e4, 1e4)))
@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
def test_wave_stays_finite(gpu_ready, height, wavelength, phase, mode, points):
    from shaderdemo_addon.effects import wave

    params = np.array([height, 2 * np.pi / wavelength, phase, mode])
    normals = np.tile([0.0, 0.0, 1.0], (len(points), 1))
    got_positions, got_normals = gpu_probe.wave_on_gpu(points, normals, params)
    assert np.isfinite(got_positions).all() and np.isfinite(got_normals).all()
    ref_positions, _ = wave.wave_reference(points.astype(np.float64), normals, params)
    small = np.abs(params[1] * points[:, :2].astype(np.float64)).max(axis=1) < 100  # float32 sin is exact enough there
    assert np.abs(got_positions - ref_positions)[small].max(initial=0.0) < 1e-3 * max(1.0, abs(height))


@given(shape=st.sampled_from(["SQUARE", "RECTANGLE", "DISK", "ELLIPSE"]), size=values(0.0, 1e6),
       size_y=values(0.0, 1e6), height=values(-1e3, 1e3), tilt=values(0.0, 3.2), power=values(0.0, 1e7),
       units=st.sampled_from(["BLENDER", "ORIGINAL"]))
@example(shape="RECTANGLE", size=1.401298464324817e-45, size_y=12718.0, height=0.0, tilt=2.0, power=86.0,
         units="BLENDER")  # 1e4 times longer than wide, through the floor (found by this fuzz)
@example(shape="RECTANGLE", size=338149.4375, size_y=1e6, height=-1.401298464324817e-45, tilt=2.703125,
         power=1173334.0, units="BLENDER")  # 1000 km through the floor: points beside its plane (found by this fuzz)
@settings(max_examples=12, suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
def test_area_lights_stay_finite_and_match_float64(gpu_ready, shape, size, size_y, height, tilt, power, units):
    """An area light over the white floor (helpers.area_light_cases): sizes 0 .. 1e6 m, on the floor's
    plane, under it, edge-on and grazing, powers 0 .. 1e7 W; the Principled and the Lambert paths. No NaN
    or Inf; the GPU within 1e-3 of the brightest reference pixel and 1e-5 of the light's radiance."""
    import bpy

    from helpers import area_light_cases as cases
    from shaderdemo_addon.scene import area_lights

    scene = bpy.data.scenes.new("fuzz_area")
    try:
        scene.render.engine = "SHADERDEMO"
        cases.floor_scene(scene, units)
        height = float(flush_denormals(np.float64(height)))  # the GPU flushes a denormal position to 0
        location = (0.3, -0.2, height)
        aim = (0.3 + math.sin(tilt), -0.2, height - math.cos(tilt))
        ob = cases.area_light(scene, shape=shape, size=float(size), size_y=float(size_y), location=location,
                              aim_at=aim, power=float(power))
        image = gpu_ready.render_image(scene)[..., :3]
        assert np.isfinite(image).all()
        lights = [] if not gpu_ready.last_frame_stats()["local_lights"] else [cases.expected_light(ob)]
        expected = cases.floor_reference(lights)
        assert np.isfinite(expected).all()
        # float32's arcs of a light seen edge-on or from right beside it cancel: up to 16 arcs of up to pi
        # each at float32's 6e-8, ~1e-5 of its radiance (pi x colour / area: what a point it covers gets)
        covered = np.pi * float(lights[0].color.max()) / area_lights.area(lights[0].half_x, lights[0].half_y,
                                                                          lights[0].ellipse) if lights else 0.0
        # a long light's corners are rounded to float32 steps of its long side, which is up to 1e4 of its short
        # side (area_lights' floor): where a surface cuts it, the clipped polygon's short side moves by 16 such
        # steps of the long one (measured: a 1.27 m x 12.7 km light through the floor, 2.1e-3 of the pixel)
        sides = sorted(float(np.linalg.norm(h)) for h in (lights[0].half_x, lights[0].half_y)) if lights else (1, 1)
        elongated = 16 * 6e-8 * sides[1] / max(sides[0], 1e-30) * float(expected.max())
        bound = np.full(image.shape[:2], 1e-3 * max(expected.max(), 1e-3) + 1e-5 * covered + elongated)
        # a floor point within 16 float32 steps of the light's size from its plane may fall on either side of it
        # (measured: a 338 km x 1000 km light through the floor gave a point beside its plane 1.05e-6, not 5e-8)
        if lights:
            light = lights[0]
            normal = np.cross(light.half_x, light.half_y)
            x, y = ortho_pixel_centres(cases.FLOOR_SIZE, cases.FLOOR_SIZE, cases.FLOOR_SCALE)
            offset = np.stack([x, y, np.zeros_like(x)], axis=-1) - light.position
            reach = 16 * 6e-8 * (np.linalg.norm(light.position) + sides[0] + sides[1])
            bound[np.abs(offset @ normal) <= reach * max(np.linalg.norm(normal), 1e-300)] += covered
        assert (np.abs(image - expected).max(axis=-1) <= bound).all(), np.abs(image - expected).max()
    finally:
        objects = [o for o in scene.objects]
        data = [o.data for o in objects]
        bpy.data.batch_remove(objects)
        bpy.data.batch_remove([d for d in data if d is not None])
        bpy.data.scenes.remove(scene)
