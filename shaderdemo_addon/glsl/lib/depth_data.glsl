/* What depth_lib.glsl needs of the camera and the depth target (std140; packed and bound from the
 * frame context by draw/depth_reconstruction.py: bind_depth). The projection is the one the depth
 * target was drawn with: this sample's, jittered in a frame of several samples. */
struct DepthData {
  vec4 projection_x;     /* row 0 of the projection (view -> clip x) */
  vec4 projection_y;     /* row 1 (view -> clip y) */
  vec4 projection_zw;    /* P22, P23, P32, P33: clip z and w of view z (x and y do not reach them) */
  vec4 inverse_xy;       /* inverse of [[P00, P01], [P10, P11]], row by row */
  vec4 view_to_world[3]; /* rows 0-2 of inverse(view): the camera's axes and its position */
  vec4 size;             /* xy: the depth target's size in pixels, zw: 1 / size */
  vec4 depth_range;      /* x: the view depth at window depth 0 (clip start), y: at 1 (clip end) */
};
