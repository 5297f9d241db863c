"""Light units: what a light's strength or power and the World mean to our shading.

*Blender* (every scene the add-on did not build): the units EEVEE and Cycles use, so a scene
looks as bright as it does there. A sun gives `colour x strength / pi x N.L`, spot and point
lights fall off by the inverse square (`colour x power / (4 pi^2 d^2)`), the ambient term is
what a uniform World gives an unoccluded diffuse surface (its colour), and nothing is clamped:
the view transform maps the HDR values for display, as it does for EEVEE.

*Original* (the demo scenes): the demo program's units. A sun gives `colour x strength x N.L`,
spot and point lights the original fall-off, the ambient is the scene's Ambient colour (0.2
grey) and Saturate clamps as the original did.

Measured on a white diffuse plane (benchmarks/eevee_light_units.py, tests/test_light_units.py).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

DEMO_KEY = "shaderdemo_demo"  # custom property marking a scene as a built demo (blender/demos.py)
BLENDER, ORIGINAL = "BLENDER", "ORIGINAL"
SUN_SCALE = {BLENDER: 1.0 / math.pi, ORIGINAL: 1.0}  # a diffuse surface reflects E / pi of irradiance E
DEFAULT_FALLOFF = {BLENDER: "INVERSE_SQUARE", ORIGINAL: "ORIGINAL"}  # for lights left at "Light Units"


def scene_light_units(scene, value: str | None = None) -> str:
    """The scene's Light Units (`value`: the setting as the boundary read it). A demo scene saved
    before the setting existed has it unset: it was built for the Original units, so it keeps
    them (handlers.py also writes that on load)."""
    props = scene.shaderdemo
    if props.get("light_units") is None and scene.get(DEMO_KEY) is not None:
        return ORIGINAL
    return props.light_units if value is None else value


def light_falloff(light_settings, units: str) -> str:
    """A spot or point light's fall-off: its own choice, or the units' when it follows them."""
    choice = light_settings.falloff
    return DEFAULT_FALLOFF[units] if choice == "UNITS" else choice


def _uses_nodes(world) -> bool:
    with warnings.catch_warnings():  # World.use_nodes is deprecated (always on) from Blender 5.0
        warnings.simplefilter("ignore", DeprecationWarning)
        return bool(getattr(world, "use_nodes", True))


def _source_node(socket):
    """The node feeding `socket`, through reroutes; None when nothing (unmuted) does."""
    while socket is not None and socket.is_linked:
        link = socket.links[0]
        if link.is_muted:
            return None
        node = link.from_node
        if node.type != "REROUTE":
            return node
        socket = node.inputs[0]
    return None


def world_color(world, read_color=lambda world: world.color) -> tuple[np.ndarray, str | None]:
    """(rgb, note): the radiance of a uniform World, which is also what it gives an unoccluded
    diffuse surface of albedo 1 in EEVEE (irradiance pi C, reflected C).

    Without nodes: the World's colour. With nodes: the active World Output's Surface, when it is a
    Background (or Emission) node with an unlinked colour and strength: colour x strength; nothing
    connected: black, as EEVEE renders it. Anything else (a sky or image texture, mixed shaders) is
    not one colour: its viewport colour (World > Viewport Display) is used, with a note saying so.
    `read_color(world)` reads that colour (the snapshot reads it through the boundary).
    """
    if world is None:
        return np.zeros(3), None
    tree = world.node_tree if _uses_nodes(world) else None
    if tree is None:
        return np.array(read_color(world), dtype=np.float64), None
    outputs = [n for n in tree.nodes if n.type == "OUTPUT_WORLD" and getattr(n, "target", "ALL") in {"ALL", "EEVEE"}]
    output = next((n for n in outputs if n.is_active_output), outputs[0] if outputs else None)
    if output is None:
        return np.zeros(3), None
    source = _source_node(output.inputs["Surface"])
    if source is None:
        return np.zeros(3), None
    if source.type in {"BACKGROUND", "EMISSION"}:
        color, strength = source.inputs["Color"], source.inputs["Strength"]
        if _source_node(color) is None and _source_node(strength) is None:
            return np.array(color.default_value[:3], dtype=np.float64) * float(strength.default_value), None
    return (np.array(read_color(world), dtype=np.float64),
            f"World '{world.name}' is not one uniform colour (its Surface comes from {source.name}): the ambient "
            f"and background use its Viewport Display colour")
