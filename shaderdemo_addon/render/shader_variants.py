"""Every shader the code can build, enumerated from the builders themselves: each effect's fixed
shaders (blur taps x sampling modes, downscales, composites, outline hull and screen edges, shadow
depth, wireframe, inspector) and the surface families (lit, cel) over every light count class, shadow
count, shadow filter, extra output and the registry's slot fillers, and their render-pass draws. For validating the GLSL with other compilers than this
machine's (tests/test_glsl_validation.py); nothing here is compiled until a builder is called."""

from __future__ import annotations

from typing import Callable

# Light counts that compile differently: none (the code is left out), one, several (a loop), the most.
SUN_COUNT_CLASSES = (0, 1, 2)
LOCAL_LIGHT_COUNT_CLASSES = (0, 1, 2)
# Shadow-map counts: one, two, four (a slot's block repeats unchanged past the first), the most.
SHADOW_COUNT_CLASSES = (1, 2, 4)


def every_shader() -> dict[str, Callable]:
    """Shader or variant name -> builder (a create-info maker, as the shader cache takes)."""
    from .. import effects
    from ..draw import shader_bindings
    from ..effects import render_passes, shadows
    from ..effects.lit.surface_variants import every_surface_variant
    from ..draw.frame_data import MAX_LOCAL_LIGHTS, MAX_SHADOWS, MAX_SUNS

    builders: dict[str, Callable] = {}
    for effect in effects.EFFECTS:
        builders.update(effect.shaders)
    counts = ((*SUN_COUNT_CLASSES, MAX_SUNS), (*LOCAL_LIGHT_COUNT_CLASSES, MAX_LOCAL_LIGHTS))
    for family in (e.module.SURFACE_FAMILY for e in effects.EFFECTS if hasattr(e.module, "SURFACE_FAMILY")):
        builders.update(every_surface_variant(family, counts, (*SHADOW_COUNT_CLASSES, MAX_SHADOWS),
                                              tuple(sorted(shadows.FILTER_CODES.values()))))
        builders.update(render_passes.every_pass_variant(family, 2, 2, MAX_SHADOWS, max(shadows.FILTER_CODES.values())))
    builders["point"] = lambda: shader_bindings.point_shader_info(0.0)  # the frames' shader-binding resync
    return builders
