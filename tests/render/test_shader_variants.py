"""Shader variants made from typed keys and the registry: no variant's push constants pass Blender's
128-byte minimum (what Blender warns about when a create-info is made, caught from its console for every
shader the code can build); every slot filler of the registry is in the validated variants without being
listed; a variant's defines, slot calls and ObjectData members come from its key and the registry; the
image path and the alpha test are compiled in only for the materials that need them."""

from __future__ import annotations

import gpu

from shaderdemo_addon.core.shader_log import console_capture
from shaderdemo_addon.draw.composition import SLOT_CALLS, SlotFiller, composition, slot_defines
from shaderdemo_addon.effects import EFFECTS, cel, lit
from shaderdemo_addon.effects.lit.surface_variants import PassWrites, ShadowKey, SurfaceVariant, may_discard
from shaderdemo_addon.render.shader_variants import every_shader
from shaderdemo_addon.scene.materials import MaterialLook

PUSH_CONSTANT_WARNING = "Push constants have a minimum supported size"


def built_with_console(builder) -> str:
    with console_capture() as console:
        builder()
    return console.text


def test_the_harness_sees_blenders_push_constant_warning(addon):
    def too_many():
        info = gpu.types.GPUShaderCreateInfo()
        for index in range(9):  # 144 bytes
            info.push_constant("VEC4", f"constant_{index}")
        return info

    assert PUSH_CONSTANT_WARNING in built_with_console(too_many)


def test_no_variant_passes_128_bytes_of_push_constants(addon):
    shaders = every_shader()
    assert len(shaders) > 100
    over = {name: text for name, builder in shaders.items()
            if PUSH_CONSTANT_WARNING in (text := built_with_console(builder))}
    assert over == {}, list(over)[:10]


def test_every_registered_slot_filler_is_validated():
    """render/shader_variants.py takes the fillers from the registry: each is in some variant of each
    surface family, alone and with the others."""
    names = list(every_shader())
    fillers = composition().fillers
    assert {f.effect for f in fillers} >= {"wave"}
    for family in (lit.SURFACE_FAMILY, cel.SURFACE_FAMILY):
        for filler in fillers:
            assert f"{family.name}[suns=1,local=1,shadows=0,+{filler.function}]" in names
        every = "".join(f",+{f.function}" for f in fillers)
        assert any(name.startswith(f"{family.name}[") and name.endswith(every + "]") for name in names)


def test_a_variants_defines_come_from_its_key():
    filler = SlotFiller("lit_terms", "made_up_term", "made_up_lib.glsl", lambda ob: True, effect="made_up")
    key = SurfaceVariant(lit.SURFACE_FAMILY, 2, 1, ShadowKey(2, 1, cascaded=1, blend_bands=True), fillers=(filler,),
                         render_passes=PassWrites(("NORMAL", "IDS"), group_first=3, group_count=2))
    defines = key.defines()
    assert ("SUN_COUNT", "2") in defines and ("LOCAL_LIGHT_COUNT", "1") in defines
    assert ("SHADOW_COUNT", "2") in defines and ("SHADOW_CASCADED", "1") in defines and "SHADOW_BLEND_BANDS" in defines
    assert ["RENDER_PASSES", "WRITE_PASS_NORMAL", "WRITE_PASS_IDS"] == [d for d in defines if isinstance(d, str)][:3]
    assert ("LIGHT_GROUP_FIRST", "3") in defines and ("LIGHT_GROUP_COUNT", "2") in defines
    assert key.render_passes.outputs() == ["out_pass_normal", "out_pass_ids", "out_group_0", "out_group_1"]
    assert slot_defines(key.fillers) == [("SLOT_LIT_TERMS", "terms += made_up_term(s);")]
    assert key.name == ("lit[suns=2,local=1,shadows=2,filter=1,cascaded=1,bands,render_passes,write_pass_normal,"
                        "write_pass_ids,LIGHT_GROUP_FIRST=3,LIGHT_GROUP_COUNT=2,+made_up_term]")
    # a key without shadow maps compiles none of their switches
    assert not [d for d in SurfaceVariant(cel.SURFACE_FAMILY).defines() if "SHADOW" in str(d)]


def test_every_slot_has_a_call_and_the_object_block_has_every_effects_members():
    assert set(SLOT_CALLS) == {"vertex", "vertex_outputs", "normal", "shading", "principled_inputs", "lit_terms",
                               "after_lighting"}
    name, members = composition().object_data_define
    assert name == "OBJECT_EFFECT_DATA"
    declared = [(e.name, *member, 1)[:4] for e in EFFECTS for member in (e.hook("OBJECT_DATA") or ())]
    assert members == " ".join(f"{t.lower()} {n}{f'[{c}]' if c > 1 else ''};" for _, t, n, c in declared)
    assert ("wave", "VEC4", "wave", 1) in declared and ("cel", "VEC4", "cel_factors", 2) in declared
    assert composition().effect_floats == sum({"VEC4": 4, "MAT4": 16}[t] * c for _, t, _, c in declared)


def test_the_image_path_and_the_alpha_test_compile_only_where_a_material_needs_them():
    """A constant-colour opaque material's variant runs no image code and no discard (its name is the
    plain one); an image, or a clip or dither of an alpha below 1, compiles them in. Blender 5.0's default
    render method is Dithered: at alpha 1 it never discards, so it needs no test."""
    plain = SurfaceVariant(lit.SURFACE_FAMILY, 1, 0)
    assert {"SURFACE_NO_IMAGE", "SURFACE_NO_ALPHA_TEST"} <= set(plain.defines())
    assert plain.name == "lit[suns=1,local=0,shadows=0]"
    full = SurfaceVariant(lit.SURFACE_FAMILY, 1, 0, images=True, alpha_test=True)
    assert not {"SURFACE_NO_IMAGE", "SURFACE_NO_ALPHA_TEST"} & set(full.defines())
    assert full.name == "lit[suns=1,local=0,shadows=0,image,alpha_test]"
    image = object()  # may_discard reads only whether there is one
    assert not may_discard(MaterialLook((0.8, 0.8, 0.8, 1.0), blend="HASHED"))
    assert not may_discard(MaterialLook((0.8, 0.8, 0.8, 0.5)))  # opaque: alpha is not drawn
    assert not may_discard(MaterialLook((0.8, 0.8, 0.8, 0.5), blend="BLEND"))  # blended: kept, premultiplied
    assert may_discard(MaterialLook((0.8, 0.8, 0.8, 0.99), blend="HASHED"))
    assert may_discard(MaterialLook((0.8, 0.8, 0.8, 1.0), image=image, alpha_from_image=True, blend="CLIP"))
    assert not may_discard(MaterialLook((0.8, 0.8, 0.8, 1.0), image=image, image_color=True, blend="CLIP"))
