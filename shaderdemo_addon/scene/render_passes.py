"""The passes a view layer asks to be written besides Combined, for the compositor: Blender's own
(its `use_pass_*` flags), one `Combined_<group>` per light group (`view_layer.lightgroups`), one
`Shadow_<light>` per shadow-casting light, and our NPR passes (`view_layer.shaderdemo`).

What each pass holds and which effect draws it: effects/render_passes; which of Blender's we do not
make (listed once in the frame's stats as `unsupported_passes`): every flag below without a
PassFormat in MADE."""

from __future__ import annotations

from dataclasses import dataclass, field

from . import boundary


@dataclass(frozen=True)
class PassFormat:
    """A pass as the Render Result holds it: its name, its channel ids (one letter each) and kind."""

    name: str
    channels: str  # "Z", "XYZ", "RGB", "RGBA", "X"
    kind: str  # register_pass's type: 'VALUE', 'VECTOR' or 'COLOR'


# Blender's passes we make, by the view-layer flag that asks for them (channels as EEVEE's and Cycles').
MADE = {
    "use_pass_z": PassFormat("Depth", "Z", "VALUE"),
    "use_pass_mist": PassFormat("Mist", "Z", "VALUE"),
    "use_pass_normal": PassFormat("Normal", "XYZ", "VECTOR"),
    "use_pass_position": PassFormat("Position", "XYZ", "VECTOR"),
    "use_pass_object_index": PassFormat("IndexOB", "X", "VALUE"),
    "use_pass_material_index": PassFormat("IndexMA", "X", "VALUE"),
    "use_pass_shadow": PassFormat("Shadow", "RGB", "COLOR"),
    "use_pass_emit": PassFormat("Emit", "RGB", "COLOR"),
    "use_pass_environment": PassFormat("Env", "RGB", "COLOR"),
}
# Blender's passes we do not make: what a file made for EEVEE or Cycles may ask (the flag -> its name).
NOT_MADE = {
    "use_pass_vector": "Vector", "use_pass_uv": "UV", "use_pass_ambient_occlusion": "AO",
    "use_pass_diffuse_direct": "DiffDir", "use_pass_diffuse_indirect": "DiffInd", "use_pass_diffuse_color": "DiffCol",
    "use_pass_glossy_direct": "GlossDir", "use_pass_glossy_indirect": "GlossInd", "use_pass_glossy_color": "GlossCol",
    "use_pass_transmission_direct": "TransDir", "use_pass_transmission_indirect": "TransInd",
    "use_pass_transmission_color": "TransCol", "use_pass_subsurface_direct": "SubsurfaceDir",
    "use_pass_subsurface_indirect": "SubsurfaceInd", "use_pass_subsurface_color": "SubsurfaceCol",
    "use_pass_cryptomatte_object": "CryptoObject", "use_pass_cryptomatte_material": "CryptoMaterial",
    "use_pass_cryptomatte_asset": "CryptoAsset", "use_pass_grease_pencil": "GreasePencil",
}
NOT_MADE_EEVEE = {"use_pass_volume_direct": "VolumeDir", "use_pass_bloom": "BloomCol", "use_pass_transparent": "Transp"}

# Ours (view_layer.shaderdemo: blender/properties.py), by the setting that asks for them.
OURS = {
    "use_pass_outline": PassFormat("Outline", "RGBA", "COLOR"),
    "use_pass_cel_band": PassFormat("Cel Band", "X", "VALUE"),
    "use_pass_pre_blur": PassFormat("Pre-Blur", "RGBA", "COLOR"),
}
SHADOW_FACTORS = "use_pass_shadow_factors"  # one Shadow_<light> per shadow-casting light
LIGHT_GROUP_PREFIX, SHADOW_FACTOR_PREFIX = "Combined_", "Shadow_"
COMBINED = PassFormat("Combined", "RGBA", "COLOR")
DEFAULT_MIST = (5.0, 25.0, "QUADRATIC")  # a World's Mist settings as Blender makes them (start, depth, falloff)


@dataclass(frozen=True)
class PassRequest:
    """What one view layer asks this frame: the pass names we make (ours and Blender's), its light
    groups (`Combined_<group>` each), whether each shadowed light has its factor, and what we do not make."""

    formats: dict = field(default_factory=dict)  # name -> PassFormat of every pass asked that we make
    light_groups: tuple = ()  # the view layer's light group names, in its order
    shadow_factors: bool = False
    unsupported: tuple = ()  # pass names asked for that no effect makes
    mist: tuple = DEFAULT_MIST  # the World's Mist: start, depth, falloff

    @property
    def names(self) -> frozenset:
        return frozenset(self.formats)


NO_PASSES = PassRequest()


def _flag(owner, name: str) -> bool:
    return bool(getattr(owner, name, False)) if owner is not None else False


def pass_request(view_layer, world, report: boundary.Report | None = None) -> PassRequest:
    """The passes `view_layer` asks for (None: none, as for the viewport), the World's Mist."""
    if view_layer is None:
        return NO_PASSES
    report = report or boundary.Report()
    formats = {f.name: f for flag, f in MADE.items() if _flag(view_layer, flag)}
    ours = getattr(view_layer, "shaderdemo", None)
    formats.update({f.name: f for flag, f in OURS.items() if _flag(ours, flag)})
    unsupported = [name for flag, name in NOT_MADE.items() if _flag(view_layer, flag)]
    unsupported += [name for flag, name in NOT_MADE_EEVEE.items() if _flag(getattr(view_layer, "eevee", None), flag)]
    unsupported += [f"AOV {aov.name}" for aov in getattr(view_layer, "aovs", ())]
    groups = tuple(dict.fromkeys(g.name for g in getattr(view_layer, "lightgroups", ()) if g.name))
    mist = DEFAULT_MIST
    if world is not None:  # also for the viewport's inspector, which may show the Mist unasked
        checked = boundary.mist_settings(world, report)
        mist = (float(checked.start), float(checked.depth), str(checked.falloff))
    return PassRequest(formats, groups, _flag(ours, SHADOW_FACTORS), tuple(unsupported), mist)


def registered_passes(view_layer, scene) -> list[PassFormat]:
    """Every pass the Render Result of `view_layer` holds for this engine (update_render_passes: what
    the Render Layers node offers): Combined, what it asks for, a Combined_<group> per light group,
    a Shadow_<light> per shadow-casting light of the scene when the shadow factors are asked."""
    request = pass_request(view_layer, None)
    out = [COMBINED, *(request.formats[name] for name in sorted(request.formats))]
    out += [PassFormat(LIGHT_GROUP_PREFIX + group, "RGB", "COLOR") for group in request.light_groups]
    if request.shadow_factors:
        out += [PassFormat(SHADOW_FACTOR_PREFIX + name, "X", "VALUE") for name in shadow_casting_lights(scene)]
    return out


def shadow_casting_lights(scene) -> list[str]:
    """Names of the scene's light objects whose light casts shadows (use_shadow), sorted: the scene's, not
    the view layer's, whose object list is not brought up to date before a render on 4.2 (one excluded
    from the layer gets a pass of 1: unshadowed)."""
    return sorted(ob.name for ob in scene.objects if ob.type == "LIGHT" and ob.data is not None
                  and getattr(ob.data, "use_shadow", False))
