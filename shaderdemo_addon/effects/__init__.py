"""The effect registry: every effect once, in draw order (each adds its passes to the frame graph
in turn). Properties, panels, the boundary, the snapshot, the renderer and the shader list
iterate it (effects/base.py: the contract; docs/architecture.md: adding an effect)."""

from . import blur, cel, edge_outline, inspector, lit, local_lights, outline, shadows, tessellation, wave, widgets, wireframe
from .base import Effect

EFFECTS = (
    Effect("wave", "Wave", wave, wave.settings.SETTINGS, demo="WAVE"),
    Effect("tessellation", "Tessellation", None, tessellation.settings.SETTINGS, demo="TESSELLATION"),
    Effect("shadows", "Shadows", shadows, shadows.settings.SETTINGS, demo="SHADOWS"),
    Effect("lit", "Lit", lit, demo="DIRECTIONAL_LIGHTS"),
    Effect("local_lights", "Spot and Point", local_lights, local_lights.settings.SETTINGS, demo="SPOT_LIGHT"),
    Effect("cel", "Cel Bands", cel, cel.settings.SETTINGS, demo="CEL"),
    Effect("outline", "Outline", outline, outline.settings.SETTINGS, demo="CEL"),
    Effect("edge_outline", "Screen-Space Outline", edge_outline, demo="CEL"),
    Effect("wireframe", "Wireframe", wireframe, wireframe.settings.SETTINGS, demo="TESSELLATION"),
    Effect("blur", "Blur", blur, blur.settings.SETTINGS, demo="BLUR"),
    Effect("widgets", "Light Widgets", widgets, widgets.settings.SETTINGS, demo="SPOT_LIGHT"),
    Effect("inspector", "Pass Inspector", inspector, inspector.settings.SETTINGS),
)

