"""What the boundary must flag, computed from its own rule table (shared by the sweep and the fuzz)."""

from __future__ import annotations

import math

from shaderdemo_addon.scene import boundary


def breaks_rule(struct, name, kind) -> bool:
    """Whether the value Blender now returns is outside the field's rule (what the boundary must flag)."""
    info = boundary._field(struct, name)
    read = getattr(struct, name)
    if info.kind == "ENUM":
        return read not in info.items
    if info.kind not in {"FLOAT", "INT"}:
        return False
    rule = boundary.RULES[kind].get(name) or boundary.ANY
    values = [float(v) for v in read] if info.length else [float(read)]
    lows = boundary._per_component(rule.low, info.low, len(values))
    highs = boundary._per_component(rule.high, info.high, len(values))
    return any(not math.isfinite(v) or v < lo or v > hi for v, lo, hi in zip(values, lows, highs))
