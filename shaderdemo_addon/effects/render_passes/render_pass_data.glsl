/* What render_pass_depth_frag.glsl needs besides the depth (std140; packed by
 * effects/render_passes/__init__.py: depth_pass_block; positions come from depth_lib.glsl). */
struct DepthPassData {
  vec4 mist;        /* x: start, y: depth, z: the falloff's exponent, w: 1 perspective, 0 orthographic */
  vec4 environment; /* rgb: the World's colour (the background before a transparent film) */
};
