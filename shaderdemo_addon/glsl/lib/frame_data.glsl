/* Uniform blocks shared by every pass (std140; packed by frame_data.py). */
#define MAX_SUNS 32
#define MAX_LOCAL_LIGHTS 16
#define MAX_SHADOWS 8
#define MAX_CASCADES 4

struct SunLight {
  vec4 direction; /* xyz: unit vector from the surface towards the light, w: shadow slot (-1 none) */
  vec4 color;     /* rgb: light colour x strength x its Diffuse factor (the Lambert models have no sun
                     highlight), w: its light group's index this frame (-1 none) */
  vec4 specular;  /* rgb: light colour x strength x its Specular factor (a Principled highlight's),
                     w: the sine of its angular radius (half its Angle) */
};

/* Spot, point and area lights (the frame's area lights after the others). A point light is a spot
 * whose cone never closes; an area light's shape is its centre (position) and half-axes. */
struct LocalLight {
  vec4 position;   /* xyz: world position, w: radius (inverse-square never divides by less) */
  vec4 direction;  /* xyz: unit aim (the light's -Z), w: 1 - cos(half cone angle); > 2 for a point light */
  vec4 color;      /* rgb: colour x intensity, w: cone blend width in (1 - cos) units; 0 = hard edge */
  vec4 params;     /* x: range (< 0: none), y: fall-off (a LIGHT_FALLOFF_* code),
                      z: specular strength, w: specular hardness (>= 1) */
  vec4 extra;      /* x: shadow slot (-1 none), y: light group index this frame (-1 none),
                      z: Diffuse factor (the diffuse light x), w: Specular factor (the highlight x) */
  vec4 area_x;     /* an area light's: xyz half-axis along its X (world), w: 1 Disk or Ellipse, 0 Square or Rectangle */
  vec4 area_y;     /* xyz: half-axis along its Y, w: its area (m^2); spot and point lights: zeros */
};

/* One light's shadow map (effects/shadows/__init__.py): a spot's single perspective map, a sun's single
 * map, or a sun's cascades (effects/shadows/cascades.py), each an orthographic view drawn into its own
 * tile of the map. A sun's cascades share its rotation: light space (light_view) scaled and
 * offset into each cascade's clip space. */
struct ShadowData {
  mat4 light_view_projection; /* world -> clip of a single map (cascade 0) */
  mat4 light_view;            /* a sun's world -> light space (a rotation) */
  vec4 cascade_scale[MAX_CASCADES];  /* xyz: cascade clip = light space x scale + offset */
  vec4 cascade_offset[MAX_CASCADES];
  vec4 depth[MAX_CASCADES];  /* x: near, y: far (along the light), z: world size of a texel (at unit
                                distance for a spot), w: the light's size (a sun's tan(angle / 2), a
                                spot's or point's radius; 0: hard) */
  vec4 tile[MAX_CASCADES];   /* xy: first texel of the cascade's tile in the map, z: tile side in texels */
  vec4 splits;     /* view distance where cascade i ends (unused cascades: 3e38) */
  vec4 blend;      /* width of the band before splits[i] in which cascade i fades into cascade i + 1 */
  vec4 view;       /* a world point's view distance is dot(view.xyz, p) + view.w (the camera's) */
  vec4 bias;       /* x: constant, y: slope-scaled, z: normal offset (texels of each cascade), w: filter */
  vec4 light;      /* xyz: direction towards a sun (w 0) or a spot's position (w 1) */
  vec4 info;       /* x: 1 perspective / 0 orthographic, y: cascade count, zw: map size in texels */
};

struct FrameData {
  mat4 view_projection;
  vec4 camera_position;  /* xyz: eye (perspective) or unit vector towards the viewer (ortho); w: 1 or 0 */
  vec4 ambient;          /* rgb: ambient floor (the World's diffuse light's constant term); w: the render
                          * sample's turn in [0, 1), which dithers step by (effects/sampling sample_turn) */
  ivec4 counts;          /* x: suns, y: saturate (1) or HDR (0), z: local lights, w: the World's light group (-1 none) */
  SunLight suns[MAX_SUNS];
  LocalLight local_lights[MAX_LOCAL_LIGHTS];
  ShadowData shadows[MAX_SHADOWS];
  vec4 world_sh[8];      /* rgb: the World's diffuse harmonics after the constant term (world_light_lib.glsl) */
  vec4 world_sun[2];     /* the sun taken out of the World: xyz direction towards it, then rgb irradiance / pi */
};

/* One drawn object. OBJECT_EFFECT_DATA: the members object effects add (each effect's OBJECT_DATA,
 * vec4 and mat4 only, in registry order: draw/composition.py), e.g. `vec4 wave;` of effects/wave. */
#ifndef OBJECT_EFFECT_DATA
#  define OBJECT_EFFECT_DATA
#endif
struct ObjectData {
  mat4 model;
  mat4 normal_matrix;  /* cofactor of the model matrix (upper 3x3 used) */
  mat4 model_view_projection; /* object -> clip, the camera's, multiplied in float64 (frame_data.py) */
  vec4 pass_data;      /* the render passes': x the object's pass index, y its light group index this
                          frame (-1 none), zw unused (surface_lib.glsl: write_render_passes) */
  OBJECT_EFFECT_DATA
};

/* The drawn objects' blocks, OBJECT_CHUNK to a uniform buffer (draw/frame_data.py: ObjectBlocks), so that
 * one instanced draw reaches every instance's block: instance gl_InstanceID of a draw is the object in
 * slot object_base + gl_InstanceID (a draw of one object: gl_InstanceID 0, object_base its slot). The
 * fragment stage reads the slot its vertex stage passed on (v_object_index, flat: a surface's interface);
 * every stage reads its object as `object_data`. */
#ifndef OBJECT_CHUNK
#  define OBJECT_CHUNK 1
#endif
struct ObjectChunk {
  ObjectData objects[OBJECT_CHUNK];
};
#ifdef GPU_VERTEX_SHADER
#  define OBJECT_INDEX (object_base + gl_InstanceID)
#else
#  define OBJECT_INDEX v_object_index
#endif
#define object_data object_chunk.objects[OBJECT_INDEX]
