"""A Principled BSDF's specular inputs as our surfaces take them: Metallic, Roughness, IOR, Specular IOR
Level, Specular Tint and Transmission Weight, constants (or a Value node), each kept where Blender keeps
it (EEVEE clamps metallic, roughness and transmission to [0, 1]). Metallic, Roughness, Specular IOR
Level and Alpha may come from an image or attribute through a chain of nodes (principled_maps.py:
effects/principled_maps draws them); another linked input is drawn with its own value and named. Drawn by effects/lit
(principled_lib.glsl) in the Blender light units."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .principled_maps import PrincipledMaps, read_maps

MAX_IOR = 1.0e6  # a huger IOR is a mirror already (F0 = 1 - 4e-6)


@dataclass(frozen=True)
class Bsdf:
    """What of a Principled BSDF the shaders take."""

    metallic: float = 0.0
    roughness: float = 0.5
    ior: float = 1.5
    specular_level: float = 0.5  # Specular IOR Level (0.5: the IOR's own F0)
    specular_tint: tuple = (1.0, 1.0, 1.0)
    transmission: float = 0.0
    maps: PrincipledMaps | None = None  # the inputs read from an image (their constants above are unused)

    def packed(self) -> tuple[tuple, tuple]:
        """The two push constants: (metallic, roughness, dielectric F0, IOR), (tint rgb, transmission)."""
        return ((self.metallic, self.roughness, dielectric_f0(self.ior, self.specular_level), self.ior),
                (*self.specular_tint[:3], self.transmission))

    @property
    def plain(self) -> bool:
        """Blender's broad default highlight and no metal or glass: the Original units' Lambert draws
        it without a word (as it always did)."""
        return (self.maps is None and self.metallic == 0.0 and self.transmission == 0.0
                and self.specular_level <= 0.5 + 1e-6 and (self.roughness >= GLOSSY_ROUGHNESS or self.specular_level == 0.0))


DEFAULT_SURFACE = Bsdf()  # a new material's Principled, and EEVEE's surface of an object without one
GLOSSY_ROUGHNESS = 0.2  # below this a Principled's highlight is named in the Original units (mirror-like)
INPUTS = ("Metallic", "Roughness", "IOR", "Specular IOR Level", "Specular Tint", "Transmission Weight")


def f0_from_ior(ior):
    ratio = (np.asarray(ior, np.float64) - 1.0) / (np.asarray(ior, np.float64) + 1.0)
    return ratio * ratio


def dielectric_f0(ior: float, level: float) -> float:
    """F0 of the dielectric layer: the IOR's, scaled by 2 x Specular IOR Level (Blender's rule), at most 1."""
    return float(min(f0_from_ior(ior) * 2.0 * max(level, 0.0), 1.0))


def _number(value: float, low: float, high: float, nan: float) -> float:
    value = float(value)
    return nan if value != value else min(max(value, low), high)


def read_bsdf(node, source_socket, alpha_socket=None) -> tuple[Bsdf, tuple]:
    """(the node's Bsdf, what of it is not read, in words): constants and Value nodes are read, chains of
    them, and images through chains into the inputs principled_maps.py reads; another linked input (an
    attribute, a texture into IOR) is drawn with the socket's own value, named. `alpha_socket`: the Alpha
    input when its source is for the maps to read (material_nodes.py raises when they do not)."""
    values, linked, unread = {}, {}, []
    for name in INPUTS:
        socket = node.inputs.get(name)
        if socket is None:
            continue
        found = source_socket(socket)
        if found is not None and found[0].type == "VALUE":
            values[name] = found[0].outputs[0].default_value
            continue
        if found is not None and name == "Specular Tint":
            unread.append(f"its Principled '{name}' comes from node '{found[0].name}', which is not read: its "
                          "own value is drawn")
        elif found is not None:
            linked[name] = socket
        values[name] = socket.default_value
    if alpha_socket is not None:  # an Alpha material_nodes.alpha_value does not read: the maps may
        linked["Alpha"] = alpha_socket
    maps, constants, chain_unread = read_maps(node, linked)
    values.update(constants)
    unread += [why for name, why in chain_unread.items() if name != "Alpha"]  # an Alpha not read: material_nodes
    tint = values.get("Specular Tint", (1.0, 1.0, 1.0))
    tint = tuple(_number(c, 0.0, 1.0e3, 1.0) for c in tuple(tint)[:3]) if hasattr(tint, "__len__") else (1.0,) * 3
    bsdf = Bsdf(metallic=_number(values.get("Metallic", 0.0), 0.0, 1.0, 0.0),
                roughness=_number(values.get("Roughness", 0.5), 0.0, 1.0, 0.5),
                ior=_number(values.get("IOR", 1.5), 1e-5, MAX_IOR, 1.5),
                specular_level=_number(values.get("Specular IOR Level", 0.5), 0.0, 1.0e6, 0.5),
                specular_tint=tint,
                transmission=_number(values.get("Transmission Weight", 0.0), 0.0, 1.0, 0.0), maps=maps)
    return bsdf, tuple(unread)


def original_units_warning(name: str, bsdf: Bsdf) -> str:
    """What a Principled material loses in the Original light units (Lambert there, as the demo program)."""
    mapped = "" if bsdf.maps is None else f"; its {', '.join(n for n, _ in bsdf.maps.inputs)} from an image or attribute"
    return (f"material '{name}': its Principled specular (Metallic {bsdf.metallic:g}, Roughness {bsdf.roughness:g}, "
            f"Specular IOR Level {bsdf.specular_level:g}, Transmission {bsdf.transmission:g}{mapped}) is drawn in the "
            "Blender "
            "light units only: this scene's Light Units are Original (Lambert)")
