/* What render_pass_depth_frag.glsl needs of the camera and the World (std140; packed by
 * effects/render_passes/__init__.py: depth_pass_block). */
struct DepthPassData {
  vec4 inverse_view_projection[4]; /* rows of inverse(this sample's view-projection) */
  vec4 camera;                     /* xyz: the eye; w: 1 perspective, 0 orthographic */
  vec4 mist;                       /* x: start, y: depth, z: the falloff's exponent */
  vec4 environment;                /* rgb: the World's colour (the background before a transparent film) */
};
