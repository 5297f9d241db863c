/* The blur pass's weights (std140; packed by effects/blur/__init__.py). */
#define MAX_BLUR_TAPS 16

struct BlurData {
  vec4 direction;              /* xy: (1, 0) horizontal or (0, 1) vertical, in texels */
  ivec4 count;                 /* x: entries of taps used (centre + pairs) */
  vec4 taps[MAX_BLUR_TAPS];    /* x: offset in texels, y: weight */
};
