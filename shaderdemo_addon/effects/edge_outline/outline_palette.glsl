/* Colours (rgb) and widths in pixels (w) of the screen-space outlines, slot 0 unused. */
#define MAX_SCREEN_OUTLINES 15

struct OutlinePalette {
  vec4 entries[MAX_SCREEN_OUTLINES + 1];
};
