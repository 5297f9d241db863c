"""The effect registry: every effect once, in draw order (each adds its passes to the frame graph
in turn, and the post chain runs in this order). Properties, panels, the boundary, the snapshot,
the renderer and the shader list iterate it, and the object shaders are composed from it: its
effects' ObjectData members and slot fillers (draw/composition.py; effects/base.py: the contract;
docs/architecture.md: adding an effect)."""

from importlib import import_module
from importlib.util import find_spec

from ..draw import composition
from .base import Effect


def effect(name: str, label: str) -> Effect:
    """The effect in effects/<name>/: its module, then its settings.py's SETTINGS if it has one (a
    settings module may use its effect's module)."""
    module = import_module(f"{__name__}.{name}")
    has_settings = find_spec(f"{__name__}.{name}.settings") is not None
    settings = import_module(f"{__name__}.{name}.settings").SETTINGS if has_settings else {}
    return Effect(name, label, module, settings)


EFFECTS = (
    effect("sampling", "Sampling"),
    effect("wave", "Wave"),
    effect("tessellation", "Tessellation"),
    effect("shadows", "Shadows"),
    effect("world", "World Light"),
    effect("holdout", "Holdout"),
    effect("lit", "Lit"),
    effect("local_lights", "Spot and Point"),
    effect("cel", "Cel Bands"),
    effect("rim", "Rim Light"),
    effect("normal_map", "Normal Maps"),
    effect("principled_maps", "Principled Maps"),
    effect("blended", "Blended Materials"),
    effect("outline", "Outline"),
    effect("edge_outline", "Screen-Space Outline"),
    effect("wireframe", "Wireframe"),
    effect("render_passes", "Render Passes"),
    effect("fog", "Depth Fog"),
    effect("post_aa", "Post Anti-Aliasing"),
    effect("blur", "Blur"),
    effect("widgets", "Light Widgets"),
    effect("inspector", "Pass Inspector"),
)
composition.use(composition.compose(EFFECTS))  # the effects' ObjectData members and slot fillers
