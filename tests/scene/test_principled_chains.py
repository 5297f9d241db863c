"""The Principled maps' node-chain reader on the CPU (scene/principled_maps.py): Blender's node math at its
edges (safe division, powers of negatives, log 0, an empty Map Range), a ColorRamp against Blender's own
ColorRamp.evaluate, and a fuzz of chains over extreme constants (no NaN or Inf may reach a table, so none
reaches the shader). The GPU against the float64 reference: tests/effects/test_principled_maps.py."""

from __future__ import annotations

import bpy
import numpy as np

from helpers import material_cases

from shaderdemo_addon.scene import principled_maps


def test_the_hard_chains_keep_every_table_finite_and_in_range():
    """Fuzz: chains of every op over extreme constants (0, +-1e30, inf, NaN) evaluate to finite socket values
    in range on the whole [0, 1] table, as the GLSL reads them."""
    rng = np.random.default_rng(3)
    extremes = [0.0, -0.0, 1.0, -1.0, 1e-30, 1e30, -1e30, np.inf, -np.inf, np.nan, 0.5, 2.5]
    x = np.linspace(0.0, 1.0, principled_maps.TABLE_SIZE)
    for _ in range(400):
        chain = principled_maps.Chain(image_node="image", weights=principled_maps.LUMINANCE)
        for _ in range(rng.integers(1, 5)):
            kind = rng.choice(["MATH", "MAP_RANGE", "CLAMP", "MIX", "INVERT"])
            pick = lambda: float(rng.choice(extremes))  # noqa: E731
            if kind == "MATH":
                op = ("MATH", str(rng.choice(list(principled_maps.MATH))), int(rng.integers(0, 2)),
                      (pick(), pick(), pick()), bool(rng.integers(0, 2)))
            elif kind == "MAP_RANGE":
                op = ("MAP_RANGE", str(rng.choice(["LINEAR", "STEPPED"])), pick(), pick(), pick(), pick(), pick(),
                      bool(rng.integers(0, 2)))
            elif kind == "CLAMP":
                op = ("CLAMP", pick(), pick(), bool(rng.integers(0, 2)))
            elif kind == "MIX":
                op = ("MIX", pick(), pick(), bool(rng.integers(0, 2)))
            else:
                op = ("INVERT", min(max(pick(), 0.0), 1.0) if not np.isnan(pick()) else 0.5)
            chain = chain.then(op)
        for name in principled_maps.MAPPED:
            values = principled_maps.socket_value(name, chain.evaluate(x), float(rng.choice([1.0, 1.5, 1e6, 1e-5])))
            assert np.isfinite(values).all() and values.min() >= 0.0 and values.max() <= 1.0, (name, chain.ops)


def test_blender_node_math_at_its_edges():
    """Blender's safe math as its GLSL gives it: x / 0 = 0, a negative to a fractional power 0 and to a whole
    power signed, log of 0 = 0, sqrt of a negative 0; a Map Range of an empty range 0; a ColorRamp's stops
    against Blender's own ColorRamp.evaluate (Constant and Linear)."""
    math = lambda op, a, b=0.0: float(principled_maps.MATH[op](np.float64(a), np.float64(b), np.float64(0.0)))  # noqa: E731
    assert math("DIVIDE", 1.0, 0.0) == 0.0 and math("POWER", -2.0, 0.5) == 0.0 and math("POWER", -2.0, 3.0) == -8.0
    assert math("POWER", 0.0, -1.0) == 0.0 and math("POWER", 0.0, 0.0) == 1.0 and math("LOGARITHM", 0.0, 10.0) == 0.0
    assert math("SQRT", -1.0) == 0.0 and math("INVERSE_SQRT", 0.0) == 0.0 and math("MODULO", 1.0, 0.0) == 0.0
    assert principled_maps.OPS["MAP_RANGE"](np.array([0.3]), "LINEAR", 0.5, 0.5, 0.0, 1.0, 4.0, False)[0] == 0.0
    material, nodes, _, _, _ = material_cases.node_material("Ramp probe")
    try:
        ramp_node = nodes.new("ShaderNodeValToRGB")
        ramp = ramp_node.color_ramp
        ramp.elements[0].color, ramp.elements[1].position = (0.2, 0.5, 0.1, 0.3), 0.7
        ramp.elements.new(0.4).color = (0.9, 0.1, 0.4, 0.8)
        x = np.linspace(0.0, 1.0, 97)
        for interpolation in ("CONSTANT", "LINEAR"):
            ramp.interpolation = interpolation
            stops = tuple((e.position, *e.color) for e in ramp.elements)
            blender = np.array([ramp.evaluate(float(v)) for v in x], np.float64)
            for channel, want in (("COLOR", blender[:, :3] @ principled_maps.LUMINANCE[:3]), ("ALPHA", blender[:, 3])):
                assert np.allclose(principled_maps.OPS["RAMP"](x, interpolation, stops, channel), want, atol=1e-6)
    finally:
        bpy.data.materials.remove(material)
