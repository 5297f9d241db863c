"""The effect registry: every effect once, in draw order (each adds its passes to the frame graph
in turn). Properties, panels, the boundary, the snapshot, the renderer and the shader list
iterate it (effects/base.py: the contract; docs/architecture.md: adding an effect)."""

from importlib import import_module

from . import (blur, cel, edge_outline, inspector, lit, local_lights, outline, sampling, shadows, tessellation, wave,
               widgets, wireframe)
from .base import Effect


def settings_of(name: str) -> dict:
    """effects/<name>/settings.py's SETTINGS (imported after the effect's module, which it may use)."""
    return import_module(f"{__name__}.{name}.settings").SETTINGS


EFFECTS = (
    Effect("sampling", "Sampling", sampling, settings_of("sampling")),
    Effect("wave", "Wave", wave, settings_of("wave")),
    Effect("tessellation", "Tessellation", tessellation, settings_of("tessellation")),
    Effect("shadows", "Shadows", shadows, settings_of("shadows")),
    Effect("lit", "Lit", lit),
    Effect("local_lights", "Spot and Point", local_lights, settings_of("local_lights")),
    Effect("cel", "Cel Bands", cel, settings_of("cel")),
    Effect("outline", "Outline", outline, settings_of("outline")),
    Effect("edge_outline", "Screen-Space Outline", edge_outline),
    Effect("wireframe", "Wireframe", wireframe, settings_of("wireframe")),
    Effect("blur", "Blur", blur, settings_of("blur")),
    Effect("widgets", "Light Widgets", widgets, settings_of("widgets")),
    Effect("inspector", "Pass Inspector", inspector, settings_of("inspector")),
)

