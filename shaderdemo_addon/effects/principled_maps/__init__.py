"""Principled inputs from an image: Metallic, Roughness, Specular IOR Level and Alpha read from one Image
Texture (or colour attribute) through a chain of nodes (a glTF ORM image's Separate Color, a roughness
map's ColorRamp or Map Range), read by scene/principled_maps.py into a per-material table.

No pass of its own: it fills the normal slot (the lookup, and the alpha before the alpha test) and the
principled_inputs slot (principled_lib.glsl calls it) with principled_maps_lib.glsl for the Lit objects with
such a material only (a constant-input Principled compiles and costs what it did). Per material: the
image (a sampler, looked up once for every input it feeds), its table (a (1 + 256) x 4 RGBA32F texture,
made once per distinct table and kept in this effect's Cache) and a push constant of the rows read and the
image's extension and interpolation.
"""

from __future__ import annotations

import hashlib
import time

import gpu
import numpy as np

from ...core.cache_lifetime import ExpiresUnusedEntries
from ...draw.composition import FillerInputs, SlotFiller
from ...scene.materials import EXTENSIONS
from ..lit import draws_principled
from ..lit.material_uniforms import set_if_read

NO_IMAGE_BIT = 1 << 7  # principled_maps_lib.glsl: EEVEE's magenta texel
ATTRIBUTE_BIT = 1 << 8  # the colour attribute (v_color) in place of the image


def mapped(look):
    """The material's PrincipledMaps, None when its Principled inputs are constants."""
    return look.bsdf.maps if look.bsdf is not None else None


def has_maps(ob) -> bool:
    return draws_principled(ob) and any(mapped(look) is not None for look in ob.materials)


def map_mode(maps, has_texture: bool) -> int:
    """principled_map_mode: the rows read (bits 0-3), the image's extension (4-5), closest (6), no image (7),
    the colour attribute instead (8)."""
    node = maps.image_node
    if node is None:
        return maps.mask() | ATTRIBUTE_BIT
    extension = EXTENSIONS.index(node.extension) if node.extension in EXTENSIONS else 0
    return maps.mask() | extension << 4 | int(node.interpolation == "Closest") << 6 | (0 if has_texture else NO_IMAGE_BIT)


def frame_key(look) -> tuple:
    """Its table's key in the frame's filler_textures (the frame's looks live through the frame)."""
    return "principled_map", id(mapped(look))


def set_map_inputs(shader, look, resources) -> None:
    """One material's image, table and mode (mode 0 and the white texel for a material without maps)."""
    maps = mapped(look)
    table = resources.filler_textures.get(frame_key(look)) if maps is not None else None
    texture = resources.image_textures.get(maps.image.name) if maps is not None and maps.image else None
    mode = map_mode(maps, texture is not None) if table is not None else 0
    if set_if_read(shader.uniform_int, "principled_map_mode", mode):
        shader.uniform_sampler("principled_map_texture", texture or resources.white_texture)
        shader.uniform_sampler("principled_map_table", table or resources.white_texture)


# the normal slot looks the source up (and sets the alpha) before the shading slot's principled_inputs read it
MAP_INPUTS = FillerInputs(push_constants=(("INT", "principled_map_mode"),),
                          samplers=("principled_map_texture", "principled_map_table"))
SLOT_FILLERS = (SlotFiller("normal", "principled_map_sample", "principled_maps_lib.glsl", has_maps,
                           inputs=MAP_INPUTS, set_material=set_map_inputs),
                SlotFiller("principled_inputs", "principled_map_inputs", "principled_maps_lib.glsl", has_maps,
                           inputs=MAP_INPUTS))


class Cache(ExpiresUnusedEntries):
    """The materials' tables by their bytes: uploaded on a table's first frame, kept while used."""

    stat_name = "principled_map_tables"

    def __init__(self) -> None:
        super().__init__()
        self.entries: dict = {}  # key -> [texture, stamp]

    def texture(self, look):
        """The texture of the look's table (made once per distinct table)."""
        table = np.ascontiguousarray(mapped(look).table(look.bsdf.ior), np.float32)
        key = hashlib.sha1(table.tobytes()).hexdigest()
        entry = self.entries.get(key)
        if entry is None:
            texture = gpu.types.GPUTexture((table.shape[1], table.shape[0]), format="RGBA32F",
                                           data=gpu.types.Buffer("FLOAT", table.size, table.ravel()))
            entry = self.entries[key] = [texture, None]
        entry[1] = self.use_stamp()
        return entry[0]

    def end_frame(self) -> None:
        now = time.monotonic()
        for key in [k for k, e in self.entries.items() if self.unused_long_enough(e[1], now)]:
            del self.entries[key]
            self.freed_this_frame.append(f"principled map table {key[:8]}")

    def clear(self) -> None:
        self.entries.clear()

    def __len__(self) -> int:
        return len(self.entries)


def plan(snapshot, frame_plan, cache: Cache) -> None:
    """The tables of this frame's materials with maps, as frame_plan.filler_textures; the UV map their image
    names, when it is not the mesh's render one, named (the render one is drawn)."""
    for ob in snapshot.objects:
        if not has_maps(ob):
            frame_plan.warnings.extend(unlit_warnings(ob))
            continue
        for look in dict.fromkeys(ob.materials):
            if mapped(look) is None:
                continue
            if frame_key(look) not in frame_plan.filler_textures:  # once a frame: one mesh's instances share it
                frame_plan.filler_textures[frame_key(look)] = cache.texture(look)
            if look.alpha_mapped and frame_plan.shadow_maps:
                frame_plan.warnings.append(f"material '{look.name}': its Alpha from an image or attribute does not "
                                           "cut its shadow (the whole surface casts)")
            arrays, uv_map = ob.entry.arrays, look.maps_uv_map
            attribute = mapped(look).attribute
            if attribute is not None and (attribute or arrays.default_color) not in arrays.corner_colors:
                frame_plan.warnings.append(f"object '{ob.name}': material '{look.name}' reads its Principled inputs "
                                           f"from the colour attribute '{attribute or '(default)'}', which its mesh "
                                           "does not have as a point or corner colour: 0 is read")
            if uv_map and uv_map != ob.entry.arrays.uv_map:
                frame_plan.warnings.append(f"object '{ob.name}': material '{look.name}' reads its Principled inputs' "
                                           f"image through the UV map '{uv_map}': the render UV map "
                                           f"'{ob.entry.arrays.uv_map}' is drawn")


def unlit_warnings(ob) -> list[str]:
    """A material with maps on an object not drawn Principled (Cel, Unlit): they are not read there."""
    return [f"object '{ob.name}': material '{look.name}': its Principled "
            f"{', '.join(n for n, _ in mapped(look).inputs)} from an image or attribute are drawn on Lit objects "
            "only"
            for look in dict.fromkeys(ob.materials) if mapped(look) is not None]
