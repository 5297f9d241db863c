"""What the boundary must flag, computed from its own rule table (shared by the sweep and the fuzz)."""

from __future__ import annotations

import math

from shaderdemo_addon.scene import boundary


OWN_RULES = {"Scene": "scene", "Object": "object", "Light": None}  # boundary.RULES of the owner's own fields


def setting_paths(owner: str) -> list[str]:
    """Every setting on <owner>.shaderdemo: its own fields and each effect's ("blur.sigma"), from the
    registry (read from annotations: tests are collected before register() gives classes their RNA)."""
    from shaderdemo_addon.blender.properties import OWNER_GROUPS
    from shaderdemo_addon.effects import EFFECTS

    own = [name for name in OWNER_GROUPS[owner].__annotations__ if name not in {e.name for e in EFFECTS}]
    return own + [f"{effect.name}.{name}" for effect in EFFECTS if owner in effect.settings
                  for name in effect.settings[owner].group.__annotations__]


def resolve(group, owner: str, path: str):
    """(struct, field, rules) of a setting path on an owner's .shaderdemo group."""
    from shaderdemo_addon.effects import EFFECTS

    if "." not in path:
        return group, path, boundary.RULES[OWN_RULES[owner]]
    effect_name, field = path.split(".")
    effect = next(e for e in EFFECTS if e.name == effect_name)
    return getattr(group, effect_name), field, effect.settings[owner].rules


def breaks_rule(struct, name, kind) -> bool:
    """Whether the value Blender now returns is outside the field's rule (what the boundary must flag)."""
    info = boundary._field(struct, name)
    read = getattr(struct, name)
    if info.kind == "ENUM":
        return read not in info.items
    if info.kind not in {"FLOAT", "INT"}:
        return False
    rules = boundary.RULES[kind] if isinstance(kind, str) else kind
    rule = rules.get(name) or boundary.ANY
    values = [float(v) for v in read] if info.length else [float(read)]
    single = info.kind == "FLOAT"  # a float32 property: its rule's bounds are float32 too
    lows = boundary._per_component(rule.low, info.low, len(values), single)
    highs = boundary._per_component(rule.high, info.high, len(values), single)
    return any(not math.isfinite(v) or v < lo or v > hi for v, lo, hi in zip(values, lows, highs))
