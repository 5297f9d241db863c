"""std140 packing of the uniform blocks declared in glsl/lib/frame_data.glsl."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.glsl_source import glsl_define, load_glsl
from ..scene import area_lights
from .composition import OBJECT_HEADER_FLOATS, VERTEX_SLOTS, composition, slot_defines, slot_files
from .shaders import shader_info

MAX_SUNS = glsl_define("frame_data.glsl", "MAX_SUNS")
MAX_LOCAL_LIGHTS = glsl_define("frame_data.glsl", "MAX_LOCAL_LIGHTS")
MAX_SHADOWS = glsl_define("frame_data.glsl", "MAX_SHADOWS")
MAX_CASCADES = glsl_define("frame_data.glsl", "MAX_CASCADES")
# One uniform buffer of object blocks: GL's guaranteed MAX_UNIFORM_BLOCK_SIZE (llvmpipe's is 65536; measured
# both: docs/benchmarks.md, "Instances")
OBJECT_CHUNK_BYTES = 16384
# Largest light colour x strength we upload: keeps every sum finite in float32.
MAX_LIGHT_VALUE = 1.0e6

# std140 layouts of glsl/lib/frame_data.glsl. Every member is 4-byte scalars in vec4 units, so a
# block is a float32 array (ints written through an int32 view) filled with numpy slices.
SUN_FLOATS = 12  # direction, color, specular
LOCAL_LIGHT_FLOATS = 28  # position, direction, color, params, extra, area_x, area_y
# light_view_projection, light_view, cascade_scale[], cascade_offset[], depth[], tile[], then splits,
# blend, view, bias, light, info
SHADOW_FLOATS = 16 + 16 + 4 * 4 * MAX_CASCADES + 6 * 4
NO_SPLIT = 3.0e38  # a cascade slot that ends nowhere (unused)
FRAME_HEADER_FLOATS = 16 + 4 + 4 + 4  # view_projection, camera_position, ambient, counts
COUNTS_OFFSET = 24
VIEW_PROJECTION = slice(0, 16)  # the only part of FrameData a sample's jitter changes
SUNS_OFFSET = FRAME_HEADER_FLOATS
LOCAL_LIGHTS_OFFSET = SUNS_OFFSET + SUN_FLOATS * MAX_SUNS
SHADOWS_OFFSET = LOCAL_LIGHTS_OFFSET + LOCAL_LIGHT_FLOATS * MAX_LOCAL_LIGHTS
WORLD_SH_OFFSET = SHADOWS_OFFSET + SHADOW_FLOATS * MAX_SHADOWS
FRAME_DATA_FLOATS = WORLD_SH_OFFSET + 4 * 8 + 4 * 2  # world_sh[8], world_sun[2]


def column_major(matrix) -> np.ndarray:
    """A 4x4 matrix (mathutils or numpy, row-major) as GLSL's column-major floats."""
    return np.asarray(matrix, dtype=np.float32).reshape(4, 4).T.ravel()


def finite_color(rgb) -> np.ndarray:
    """Light values (finite: the boundary checked them) clamped to [0, MAX_LIGHT_VALUE], which keeps
    float32 sums finite; negative light is none."""
    return np.clip(np.asarray(rgb, dtype=np.float64), 0.0, MAX_LIGHT_VALUE)


def light_group_indices(light_groups) -> dict:
    """Group name -> its index in the frame's light groups (what the shaders compare; -1 for a name
    not among them, by .get(name, -1))."""
    return {name: index for index, name in enumerate(light_groups)}


def area_members(light) -> list:
    """An area light's area_x and area_y (frame_data.glsl); zeros for a spot or point light."""
    if light.kind != "AREA":
        return [0.0] * 8
    return [*light.half_x[:3], float(light.ellipse), *light.half_y[:3],
            area_lights.area(light.half_x, light.half_y, light.ellipse)]


def pack_frame_data(camera, ambient, suns, local_lights, saturate: bool, shadows=(), light_groups=(),
                    world_group: str = "", world=None) -> bytes:
    """FrameData bytes from a CameraView, SunLight and LocalLight lists (truncated to the GLSL maxima)
    and the frame's shadow maps (effects/shadows/ ShadowMap, each with its slot and its light); each
    light's (and the World's) index in `light_groups`, the group names the render passes write;
    `world` the World's light (effects/world WorldLight: its (9, 3) `diffuse` coefficients and `sun`,
    scene/world_maps.py; None: a uniform World, `ambient` alone)."""
    slots = {id(shadow.source): shadow.slot for shadow in shadows}  # a light's map, -1: none
    groups = light_group_indices(light_groups)
    data = np.zeros(FRAME_DATA_FLOATS, np.float32)
    data[VIEW_PROJECTION] = column_major(camera.view_projection)
    if camera.is_orthographic:
        data[16:20] = [*camera.towards_viewer[:3], 0.0]
    else:
        data[16:20] = [*camera.position[:3], 1.0]
    data[20:24] = [*finite_color(ambient[:3]), 0.0]  # w: the sample's turn (with_view_projection), sample 0's
    if world is not None:
        coefficients = np.clip(np.nan_to_num(np.asarray(world.diffuse, dtype=np.float64)), -MAX_LIGHT_VALUE,
                               MAX_LIGHT_VALUE)
        data[20:23] = np.maximum(coefficients[0], 0.0)
        data[WORLD_SH_OFFSET:WORLD_SH_OFFSET + 32].reshape(8, 4)[:, :3] = coefficients[1:9]
        if world.sun is not None:
            data[WORLD_SH_OFFSET + 32:WORLD_SH_OFFSET + 35] = world.sun.direction
            data[WORLD_SH_OFFSET + 36:WORLD_SH_OFFSET + 39] = finite_color(world.sun.irradiance / np.pi)
    suns, local_lights = suns[:MAX_SUNS], local_lights[:MAX_LOCAL_LIGHTS]
    data[COUNTS_OFFSET:COUNTS_OFFSET + 4].view(np.int32)[:] = [len(suns), int(bool(saturate)),
                                                               area_lights.counts(local_lights, MAX_LOCAL_LIGHTS)[0],
                                                               groups.get(world_group, -1)]
    if suns:
        block = data[SUNS_OFFSET:SUNS_OFFSET + SUN_FLOATS * len(suns)].reshape(-1, SUN_FLOATS)
        block[:, 0:3] = [s.direction_to_light[:3] for s in suns]
        block[:, 3] = [slots.get(id(s), -1) for s in suns]
        block[:, 4:7] = finite_color([s.color[:3] * s.diffuse_factor for s in suns])  # the diffuse's
        block[:, 7] = [groups.get(s.light_group, -1) for s in suns]
        block[:, 8:11] = finite_color([s.color[:3] * s.specular_factor for s in suns])  # a Principled highlight's
        block[:, 11] = [np.sin(min(max(s.angle, 0.0), np.pi) / 2.0) for s in suns]
    if local_lights:
        block = data[LOCAL_LIGHTS_OFFSET:LOCAL_LIGHTS_OFFSET + LOCAL_LIGHT_FLOATS * len(local_lights)]
        block = block.reshape(-1, LOCAL_LIGHT_FLOATS)
        block[:] = [[*light.position[:3], light.radius, *light.axis[:3], light.one_minus_cos_half,
                     *finite_color(light.color[:3]), light.blend_width, light.range, light.falloff_code,
                     light.specular_strength, light.specular_hardness, slots.get(id(light), -1),
                     groups.get(light.light_group, -1), light.diffuse_factor, light.specular_factor,
                     *area_members(light)]
                    for light in local_lights]
    for shadow in shadows:
        block = data[SHADOWS_OFFSET + SHADOW_FLOATS * shadow.slot:SHADOWS_OFFSET + SHADOW_FLOATS * (shadow.slot + 1)]
        scale, offset = 32, 32 + 4 * MAX_CASCADES
        depth, tile, tail = 32 + 8 * MAX_CASCADES, 32 + 12 * MAX_CASCADES, 32 + 16 * MAX_CASCADES
        splits, blends = [NO_SPLIT] * MAX_CASCADES, [0.0] * MAX_CASCADES
        block[0:16] = column_major(shadow.cascades[0].view_projection)
        block[16:32] = column_major(shadow.light_view)
        for i, cascade in enumerate(shadow.cascades[:MAX_CASCADES]):
            projection = cascade.projection  # orthographic for a sun: a scale and an offset per axis
            block[scale + 4 * i:scale + 4 * i + 3] = np.diag(projection)[:3]
            block[offset + 4 * i:offset + 4 * i + 3] = projection[:3, 3]
            block[depth + 4 * i:depth + 4 * i + 4] = [cascade.near, cascade.far, cascade.texel_world, shadow.light_size]
            block[tile + 4 * i:tile + 4 * i + 3] = [*shadow.tile_origin(i), shadow.resolution]
            splits[i], blends[i] = cascade.end, cascade.blend
        block[tail:tail + 24] = [*splits, *blends, *shadow.view_distance, *shadow.bias, shadow.filter_code,
                                 *shadow.light_vector, float(shadow.perspective),
                                 float(shadow.perspective), len(shadow.cascades), *shadow.size]
    return data.tobytes()


def with_view_projection(raw: bytes, view_projection, camera_position=None, turn: float = 0.0) -> bytes:
    """FrameData bytes `raw` with another camera view_projection (a sample's jitter, lens point and time),
    given, its camera_position (the eye, or an orthographic view's direction towards the viewer), and the
    sample's dither turn (ambient.w: effects/sampling sample_turn)."""
    data = np.frombuffer(raw, np.float32).copy()
    data[VIEW_PROJECTION] = column_major(view_projection)
    if camera_position is not None:
        data[16:19] = np.asarray(camera_position, dtype=np.float64)[:3]
    data[23] = turn
    return data.tobytes()


def pack_object_data(model, normal_matrix, view_projection=None, pass_data=(0.0, -1.0), effect_data=None) -> bytes:
    """ObjectData bytes; `pass_data` the object's pass index and light group index (-1 none);
    `effect_data` the object effects' members (draw/composition.py: Composition.object_floats; zeros
    when None).

    model_view_projection is the camera's view_projection x model multiplied here in float64 and
    rounded once (identity camera when None): object -> clip in one float32 product on the GPU. World
    coordinates far from the origin never meet the rotated projection in float32, which is what made
    two planes 2 cm apart at 60 m swap depending on the view direction (docs/manual.md, "Depth")."""
    effects = np.zeros(composition().effect_floats) if effect_data is None else effect_data
    data = np.empty(OBJECT_HEADER_FLOATS + len(effects), np.float32)
    data[0:16] = column_major(model)
    data[16:32] = column_major(normal_matrix)
    model = np.asarray(model, dtype=np.float64)
    data[32:48] = column_major(model if view_projection is None else np.asarray(view_projection, np.float64) @ model)
    data[48:52] = [*pass_data, 0.0, 0.0]
    data[52:] = effects
    return data.tobytes()


def scene_shader_info(defines=(), frame: bool = True, fillers=None):
    """shader_info(defines) with the scene's uniform blocks: FrameData `frame` at slot 0 (frame=False:
    its types only, for shaders that read no frame data) and a chunk of ObjectData blocks `object_chunk`
    at slot 1 (read as `object_data`: frame_data.glsl), with the object effects' members; and the calls
    of `fillers`' slots (None: every vertex-slot filler, for the object shaders that are not surface
    variants: hulls, edges, shadow casters)."""
    fillers = composition().slot_fillers(VERTEX_SLOTS) if fillers is None else fillers
    info = shader_info((*defines, composition().object_data_define, ("OBJECT_CHUNK", str(object_chunk_size())),
                        *slot_defines(fillers)))
    info.typedef_source(load_glsl("frame_data.glsl"))  # read per build: live editing
    if frame:
        info.uniform_buf(0, "FrameData", "frame")
    info.uniform_buf(1, "ObjectChunk", "object_chunk")
    info.push_constant("INT", "object_base")  # the slot of a draw's first object in its chunk
    return info


def object_vertex_glsl(name: str, fillers=None, slots=VERTEX_SLOTS):
    """The vertex stage `name` (which calls vertex_slot.glsl's slots) after the GLSL files of
    `fillers`' `slots` (None: every vertex-slot filler, as scene_shader_info)."""
    fillers = composition().slot_fillers(VERTEX_SLOTS) if fillers is None else fillers
    return load_glsl(name, prelude=slot_files(fillers, slots))


def uniform_buffer(raw: bytes):
    """A GPU uniform buffer holding `raw` (std140 bytes)."""
    import gpu

    return gpu.types.GPUUniformBuf(gpu.types.Buffer("UBYTE", len(raw), raw))


def object_effect_blocks(objects) -> list[np.ndarray]:
    """The object effects' part of each object's ObjectData (by DrawObject.index), once a frame."""
    return [composition().object_floats(o) for o in objects]


def object_chunk_size() -> int:
    """How many ObjectData blocks one uniform buffer holds: as many as fit OBJECT_CHUNK_BYTES."""
    return max(1, OBJECT_CHUNK_BYTES // (4 * (OBJECT_HEADER_FLOATS + composition().effect_floats)))


@dataclass(frozen=True)
class ObjectBlocks:
    """The frame's ObjectData blocks for one camera: object i (DrawObject.index) in slot i % chunk of
    uniform buffer i // chunk; consecutive objects of one chunk can be drawn as the instances of one
    draw (draw/instancing.py)."""

    ubos: list
    chunk: int

    def bind(self, shader, index: int) -> None:
        """Bind the chunk of object `index` and make it the draw's first object."""
        shader.uniform_block("object_chunk", self.ubos[index // self.chunk])
        shader.uniform_int("object_base", index % self.chunk)


def object_blocks_of(rows: np.ndarray) -> ObjectBlocks:
    """ObjectBlocks from the blocks' floats (n, floats) in index order, the last chunk padded with zeros (a
    bound buffer is never smaller than the block the shaders declare)."""
    chunk = object_chunk_size()
    count = -(-len(rows) // chunk)
    padded = np.zeros((count * chunk, rows.shape[1]), np.float32)
    padded[:len(rows)] = rows
    return ObjectBlocks([uniform_buffer(part.tobytes()) for part in padded.reshape(count, -1)], chunk)


def single_object_blocks(raw: bytes) -> ObjectBlocks:
    """One made-up object's ObjectData (pack_object_data) as its own chunk, for a draw of its own (the
    light widgets, the probes): bind with .bind(shader, 0)."""
    return object_blocks_of(np.frombuffer(raw, np.float32)[None, :])


def object_uniform_buffers(objects, view_projection, effect_blocks, light_groups=(), transforms=None,
                           sample_blocks=None) -> ObjectBlocks:
    """The ObjectData blocks of `objects` (by DrawObject.index) for one camera: a sample's jitter moves
    each object's model-view-projection, so a sample makes them again; `effect_blocks`: the frame's
    object_effect_blocks; `light_groups`: the frame's group names (an object's index among them);
    `transforms` (index -> (model, normal matrix)) and `sample_blocks` (index -> effect floats): the
    objects a sample draws elsewhere or otherwise than the frame's snapshot (motion blur)."""
    if not objects:
        return ObjectBlocks([], object_chunk_size())
    groups = light_group_indices(light_groups)
    transforms, sample_blocks = transforms or {}, sample_blocks or {}
    placed = [transforms.get(o.index, (o.model, o.normal_matrix)) for o in objects]
    models = np.array([model for model, _ in placed], dtype=np.float64)
    effects = np.array([sample_blocks.get(o.index, e) for o, e in zip(objects, effect_blocks)], np.float32)
    data = np.empty((len(objects), OBJECT_HEADER_FLOATS + effects.shape[1]), np.float32)
    # as pack_object_data, for every object at once (10 000 instances: one numpy product, not 10 000)
    data[:, 0:16] = _column_major_stack(models)
    data[:, 16:32] = _column_major_stack(np.array([normal for _, normal in placed], dtype=np.float64))
    data[:, 32:48] = _column_major_stack(np.matmul(np.asarray(view_projection, np.float64), models))
    data[:, 48:52] = [(float(o.pass_index), float(groups.get(o.light_group, -1)), 0.0, 0.0) for o in objects]
    data[:, 52:] = effects
    return object_blocks_of(data)


def _column_major_stack(matrices: np.ndarray) -> np.ndarray:
    """(n, 4, 4) row-major matrices as (n, 16) GLSL column-major float32 (column_major of each)."""
    return matrices.astype(np.float32).transpose(0, 2, 1).reshape(len(matrices), 16)
