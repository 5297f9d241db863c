"""Surface shader variants by a typed key: a surface family (lit, cel) compiled for one frame's light
and shadow-map counts, the extra outputs other effects read, the slot fillers its objects use
(draw/composition.py) and, for a render-pass draw, the passes it writes. The defines and the
create-info are made from the key, never parsed back out of a define list.

llvmpipe runs both sides of every branch and unrolls only constant loops: light counts, shadow maps
and fillers compiled in are 2-6x faster than read from uniforms (measured).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gpu

from ...core.glsl_source import load_glsl
from ...draw.composition import SLOT_CALLS, SURFACE_VERTEX_SLOTS, SlotFiller, composition, slot_files
from ...scene import area_lights
from ...draw.frame_data import MAX_LOCAL_LIGHTS, MAX_SUNS, object_vertex_glsl, scene_shader_info
from ...scene.light_reach import light_list

NORMALS_TARGET = "scene_normal"  # world normal + outline id, only when a screen-space outline asks
LIGHT_TARGET = "scene_light"  # the light reaching each surface, only when the inspector shows it
CASCADE_TARGET = "scene_cascade"  # the shading tinted by the first sun's cascades, for the inspector
SURFACE_OUTPUTS = (NORMALS_TARGET, LIGHT_TARGET, CASCADE_TARGET)  # in fragment-output order
OUTPUT_DEFINES = {NORMALS_TARGET: "WRITE_NORMALS", LIGHT_TARGET: "WRITE_LIGHT", CASCADE_TARGET: "WRITE_CASCADE"}
OUTPUT_NAMES = {NORMALS_TARGET: "out_normal", LIGHT_TARGET: "out_light", CASCADE_TARGET: "out_cascade"}
FRAGMENT_SLOTS = tuple(slot for slot in SLOT_CALLS if slot not in SURFACE_VERTEX_SLOTS)
FIRST_FILLER_ATTRIBUTE = 4  # vertex inputs 0-3: pos, nor, uv, col


@dataclass(frozen=True)
class SurfaceFamily:
    """A surface shader family (lit, cel): one fragment body calling the slots; an effect with one holds
    it as SURFACE_FAMILY. push_constants: (type, name) or (type, name, array size) beyond the material's."""

    name: str
    fragment: str
    push_constants: tuple = ()
    defines: tuple = ()


@dataclass(frozen=True)
class ShadowKey:
    """The frame's shadow maps as a surface variant compiles them."""

    count: int = 0
    filter: int = 0  # a shadows.FILTER_CODES code (one scene setting)
    cascaded: int = 0  # a bit per slot whose map takes the cascade path
    blend_bands: bool = False  # the cascade bands' dither, only when there are bands
    cube: int = 0  # a bit per slot whose map is a point light's six faces
    soft: int = 0  # a bit per slot whose light has a size (soft shadows: effects/shadows ShadowMap.soft)


@dataclass(frozen=True)
class PassWrites:
    """What a render-pass draw (effects/render_passes) writes instead of the colour: out_pass_<name> for
    each of `passes` (surface_lib.glsl: NORMAL, IDS, EMISSION, SHADOW, SHADOW_MAPS), then out_group_<k>
    for the light groups group_first .. group_first + group_count - 1."""

    passes: tuple[str, ...] = ()
    group_first: int = 0
    group_count: int = 0

    def defines(self) -> list:
        out = ["RENDER_PASSES", *(f"WRITE_PASS_{name}" for name in self.passes)]
        if self.group_count:
            out += [("LIGHT_GROUP_FIRST", str(self.group_first)), ("LIGHT_GROUP_COUNT", str(self.group_count))]
        return out

    def outputs(self) -> list[str]:
        return [*(f"out_pass_{name.lower()}" for name in self.passes), *(f"out_group_{k}" for k in range(self.group_count))]


@dataclass(frozen=True)
class SurfaceVariant:
    """One member of a surface family: the key the shader cache knows it by (`name`) and builds it from."""

    family: SurfaceFamily
    suns: int = 0
    local_lights: int = 0  # spot and point lights
    shadows: ShadowKey = field(default_factory=ShadowKey)
    outputs: tuple[str, ...] = ()  # of SURFACE_OUTPUTS, in their order
    cascade_output_slot: int = -1  # the map the cascade output shows (with CASCADE_TARGET only)
    fillers: tuple[SlotFiller, ...] = ()  # in registry order
    render_passes: PassWrites | None = None
    images: bool = False  # True: a material of its objects has an image (else the image path is compiled out)
    alpha_test: bool = False  # True: one may discard (may_discard; else no discard: llvmpipe tests depth early)
    # True: its objects' spot and point lights are not the frame's first `local_lights` (LOCAL_LIGHT_LIST: their
    # indices are read from the object block; else light k is frame light k, a constant index)
    light_list: bool = False
    area_lights: int = 0  # compiled out at 0: a frame without area lights runs no area code

    @property
    def filler_samplers(self) -> tuple:
        """Its fillers' per-material samplers (set by their set_material), then their lookup tables'
        (bound with the shader: lit.bind_surface_shader), each once: sampler slots after the shadow maps."""
        return tuple(dict.fromkeys([n for f in self.fillers for n in f.inputs.samplers]
                                   + list(self.filler_tables)))

    @property
    def filler_tables(self) -> tuple:
        return tuple(dict.fromkeys(name for f in self.fillers for name, _ in f.inputs.tables))

    def defines(self) -> tuple:
        out = [*self.family.defines, ("SUN_COUNT", str(self.suns)), ("LOCAL_LIGHT_COUNT", str(self.local_lights)),
               ("AREA_LIGHT_COUNT", str(self.area_lights))]
        if self.render_passes is not None:
            out += self.render_passes.defines()
        out += [OUTPUT_DEFINES[target] for target in self.outputs]
        if CASCADE_TARGET in self.outputs:
            out.append(("SHADOW_CASCADE_SLOT", str(self.cascade_output_slot)))
        if self.shadows.count:
            out += [("SHADOW_COUNT", str(self.shadows.count)), ("SHADOW_FILTER", str(self.shadows.filter))]
            if self.shadows.cascaded:
                out.append(("SHADOW_CASCADED", str(self.shadows.cascaded)))
                if self.shadows.blend_bands:
                    out.append("SHADOW_BLEND_BANDS")
            if self.shadows.cube:
                out.append(("SHADOW_CUBE", str(self.shadows.cube)))
            if self.shadows.soft:
                out.append(("SHADOW_SOFT", str(self.shadows.soft)))
        out += ([] if self.images else ["SURFACE_NO_IMAGE"]) + ([] if self.alpha_test else ["SURFACE_NO_ALPHA_TEST"])
        out += ["LOCAL_LIGHT_LIST"] if self.light_list else []
        return tuple(out)

    @property
    def name(self) -> str:
        parts = [f"suns={self.suns}", f"local={self.local_lights}", f"shadows={self.shadows.count}"]
        parts += [f"area={self.area_lights}"] if self.area_lights else []
        if self.shadows.count:
            parts.append(f"filter={self.shadows.filter}")
            if self.shadows.cascaded:
                parts.append(f"cascaded={self.shadows.cascaded}")
                parts += ["bands"] if self.shadows.blend_bands else []
            if self.shadows.cube:
                parts.append(f"cube={self.shadows.cube}")
            if self.shadows.soft:
                parts.append(f"soft={self.shadows.soft}")
        parts += [t if t != CASCADE_TARGET else f"{t}={self.cascade_output_slot}" for t in self.outputs]
        if self.render_passes is not None:
            parts += ["=".join(d) if isinstance(d, tuple) else d.lower() for d in self.render_passes.defines()]
        parts += (["image"] if self.images else []) + (["alpha_test"] if self.alpha_test else [])
        parts += ["light_list"] if self.light_list else []
        parts += [f"+{f.function}" for f in self.fillers]
        return f"{self.family.name}[{','.join(parts)}]"

    def build(self) -> gpu.types.GPUShaderCreateInfo:
        """The create-info: lit_vert.glsl (the vertex slot, transforms) + the family's fragment body, with
        the fillers' files before each stage's text."""
        interface = gpu.types.GPUStageInterfaceInfo("surface_interface")
        interface.smooth("VEC3", "v_world_position")
        interface.smooth("VEC3", "v_normal")
        interface.smooth("VEC2", "v_uv")
        interface.smooth("VEC4", "v_color")
        interface.flat("INT", "v_object_index")  # the fragment stage's object (frame_data.glsl: OBJECT_INDEX)
        inputs = [f.inputs for f in self.fillers]
        for kind, name in dict.fromkeys(v for i in inputs for v in i.varyings):
            interface.smooth(kind, name)
        info = scene_shader_info(self.defines(), fillers=self.fillers)
        info.push_constant("VEC4", "base_color")  # material_uniforms.py: the material's inputs
        info.push_constant("VEC4", "emission")  # rgb: added after lighting; w: the alpha clip threshold
        info.push_constant("INT", "material_mode")
        for constant in self.family.push_constants:
            info.push_constant(*constant)
        info.sampler(0, "FLOAT_2D", "base_texture")
        for slot in range(self.shadows.count):
            info.sampler(1 + slot, "DEPTH_2D", f"shadow_map_{slot}")
        info.vertex_in(0, "VEC3", "pos")
        info.vertex_in(1, "VEC3", "nor")
        info.vertex_in(2, "VEC2", "uv")
        info.vertex_in(3, "VEC4", "col")  # a colour attribute, in the batches of materials that use one
        for location, (kind, name) in enumerate(dict.fromkeys(v for i in inputs for v in i.vertex_inputs),
                                                FIRST_FILLER_ATTRIBUTE):
            info.vertex_in(location, kind, name)
        for constant in dict.fromkeys(c for i in inputs for c in i.push_constants):
            info.push_constant(*constant)
        for slot, name in enumerate(self.filler_samplers, 1 + self.shadows.count):
            info.sampler(slot, "FLOAT_2D", name)
        info.vertex_out(interface)
        outputs = self.render_passes.outputs() if self.render_passes is not None else ["out_color"]
        if NORMALS_TARGET in self.outputs:
            info.push_constant("FLOAT", "outline_id")
        for slot, name in enumerate([*outputs, *(OUTPUT_NAMES[t] for t in self.outputs)]):
            info.fragment_out(slot, "VEC4", name)
        info.vertex_source(object_vertex_glsl("lit_vert.glsl", self.fillers, SURFACE_VERTEX_SLOTS))
        info.fragment_source(load_glsl(self.family.fragment, prelude=slot_files(self.fillers, FRAGMENT_SLOTS)))
        return info


def cascade_slot(plan) -> int:
    """The slot of the first sun's map, whose cascades the inspector's cascade view shows; -1: none."""
    return next((m.slot for m in plan.shadow_maps if m.is_sun), -1)


def extra_targets(plan) -> tuple[str, ...]:
    """The surface passes' outputs beyond colour and depth this frame, in fragment-output order: those
    another effect asked for in its plan hook (plan.surface_outputs)."""
    return tuple(name for name in SURFACE_OUTPUTS if name in plan.surface_outputs)


def shadow_key(plan) -> ShadowKey:
    maps = plan.shadow_maps
    if not maps:
        return ShadowKey()
    cascaded = sum(1 << m.slot for m in maps if m.cascaded)
    bands = any(c.blend > 0 for m in maps if m.cascaded for c in m.cascades)
    cube = sum(1 << m.slot for m in maps if m.is_point)
    soft = sum(1 << m.slot for m in maps if m.soft)
    return ShadowKey(len(maps), maps[0].filter_code, cascaded, bands and cascaded != 0, cube, soft)


def surface_variant(family: SurfaceFamily, snapshot, plan, ob=None, render_passes: PassWrites | None = None) -> SurfaceVariant:
    """The variant that draws `ob` (its slot fillers; None: no filler) this frame: the frame's sun and
    shadow-map counts, the spot and point lights in its list, the normals, light and cascade outputs when a
    screen-space outline or the inspector needs them; or, given `render_passes`, those passes alone. The image path and the alpha
    test are compiled in only when one of `ob`'s materials has an image, or may discard (may_discard); a
    render-pass draw keeps the alpha test (a draw of the normals alone reads the material's colour only
    there, and every material uniform it is given must stay in the shader)."""
    outputs = () if render_passes is not None else extra_targets(plan)
    looks = [ob.material(i) for i in ob.entry.arrays.triangles_by_material] if ob is not None else None
    spots, areas = area_lights.counts(snapshot.local_lights, MAX_LOCAL_LIGHTS)
    lights = list(range(spots))  # the frame's spot and point lights (its area lights follow them)
    if ob is not None:  # the lights in its list (scene/light_reach.py): the others are not in its loop
        lights = light_list(ob.light_masks[1], spots)
    return SurfaceVariant(family, min(len(snapshot.suns), MAX_SUNS), len(lights),
                          shadow_key(plan), outputs, cascade_slot(plan) if CASCADE_TARGET in outputs else -1,
                          composition().fillers_of(ob) if ob is not None else (), render_passes,
                          looks is None or any(look.image is not None for look in looks),
                          looks is None or render_passes is not None or any(may_discard(look) for look in looks),
                          lights != list(range(len(lights))), areas)


def may_discard(look) -> bool:
    """Whether the alpha test can drop a fragment of the material: it clips or dithers (Blender 5.0's
    default render method is Dithered) an alpha that can be below 1 (surface_lib.glsl: alpha is the
    colour's, times the image's when alpha comes from it; or the Principled maps')."""
    return look.blend in ("CLIP", "HASHED") and (float(look.base_color[3]) < 1.0 or look.alpha_mapped
                                                  or (look.image is not None and bool(look.alpha_from_image)))


def every_surface_variant(family: SurfaceFamily, light_counts, shadow_counts, shadow_filters) -> dict:
    """Variant name -> builder for the members of a surface family that cover every light count class,
    every shadow count with every filter, every extra output, and the registry's slot fillers (each alone
    and all at once), each against the others' extremes (for validating the GLSL on other compilers: the
    full product is thousands of shaders)."""
    output_sets = [(), (NORMALS_TARGET,), (LIGHT_TARGET,), (NORMALS_TARGET, LIGHT_TARGET)]
    most = (max(light_counts[0]), max(light_counts[1]))
    fillers = composition().fillers
    keys = set()
    for suns in light_counts[0]:
        for local in light_counts[1]:
            keys.add(SurfaceVariant(family, suns, local))
            keys.add(SurfaceVariant(family, suns, local, ShadowKey(max(shadow_counts), shadow_filters[-1]), output_sets[-1]))
    for shadows in shadow_counts:
        for shadow_filter in shadow_filters:
            keys.add(SurfaceVariant(family, 1, 1, ShadowKey(shadows, shadow_filter)))
            keys.add(SurfaceVariant(family, *most, ShadowKey(shadows, shadow_filter), output_sets[-1]))
    for areas in (1, 2):  # area lights alone, and after the most spot and point lights (16 in all)
        keys.add(SurfaceVariant(family, 1, 0, area_lights=areas))
        keys.add(SurfaceVariant(family, most[0], most[1] - areas, ShadowKey(max(shadow_counts), shadow_filters[-1]),
                                output_sets[-1], area_lights=areas))
    for images, alpha_test in ((True, True), (False, True), (True, False)):
        keys.add(SurfaceVariant(family, 1, 1, images=images, alpha_test=alpha_test))
    keys.add(SurfaceVariant(family, 1, 1, light_list=True))
    keys.add(SurfaceVariant(family, *most, light_list=True))
    for outputs in output_sets:
        keys.add(SurfaceVariant(family, 1, 1, ShadowKey(), outputs))
        keys.add(SurfaceVariant(family, 1, 1, ShadowKey(max(shadow_counts), shadow_filters[0]), outputs))
    for shadows in shadow_counts:  # cascaded sun maps: the first slot, or all; with and without bands
        for cascaded in sorted({1, (1 << shadows) - 1}):
            for bands in (False, True):
                for shadow_filter in shadow_filters:
                    keys.add(SurfaceVariant(family, 1, 1, ShadowKey(shadows, shadow_filter, cascaded, bands)))
                keys.add(SurfaceVariant(family, *most, ShadowKey(shadows, shadow_filters[-1], cascaded, bands),
                                        (*output_sets[-1], CASCADE_TARGET), 0))
    for shadows in shadow_counts:  # point lights' maps: the first slot, or all, with a sun's cascades beside them
        for cube in sorted({1, (1 << shadows) - 1}):
            keys.add(SurfaceVariant(family, 1, 1, ShadowKey(shadows, shadow_filters[-1], cube=cube)))
            cascaded = ((1 << shadows) - 1) & ~cube
            keys.add(SurfaceVariant(family, *most, ShadowKey(shadows, shadow_filters[0], cascaded, cascaded != 0, cube),
                                    output_sets[-1]))
    for shadows in (1, max(shadow_counts)):  # soft shadows: every slot soft, on each kind of map, each filter
        every = (1 << shadows) - 1
        for shadow_filter in shadow_filters:
            keys.add(SurfaceVariant(family, 1, 1, ShadowKey(shadows, shadow_filter, soft=every)))
        cascaded, cube = every & 0b101, every & 0b010  # slots 0 and 2 a sun's cascades, slot 1 a point's faces
        keys.add(SurfaceVariant(family, *most, ShadowKey(shadows, shadow_filters[-1], cascaded, True, cube, every),
                                output_sets[-1]))
    for filler in fillers:
        keys.add(SurfaceVariant(family, 1, 1, fillers=(filler,)))
    if fillers:
        keys.add(SurfaceVariant(family, *most, ShadowKey(max(shadow_counts), shadow_filters[-1]), output_sets[-1],
                                fillers=fillers))
    return {key.name: key.build for key in sorted(keys, key=lambda k: k.name)}
