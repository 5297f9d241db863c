/* FXAA 3.11 (Timothy Lottes), quality variant, on premultiplied RGBA: effects/post_aa/__init__.py
 * holds its float64 reference (fxaa_reference), which follows this file line by line.
 *
 * Compile-time (one shader per preset): STEP_COUNT search steps along the edge, STEP_LIST their
 * lengths in texels, EDGE_THRESHOLD / EDGE_THRESHOLD_MIN (the local contrast below which a pixel
 * is left alone) and SUBPIX (how much sub-pixel aliasing is removed).
 *
 * Two passes: COPY_ONLY copies the frame into the output (texelFetch: exact); then a pixel whose
 * four neighbours have its luma, or whose contrast is below the threshold, is discarded (the copy
 * stays: flat regions do not change) and the others are written. Every other output is one bilinear
 * fetch of the source, a convex mix of premultiplied texels, so it stays premultiplied. */

const float STEPS[STEP_COUNT] = float[STEP_COUNT](STEP_LIST);

/* Perceptual luma of a premultiplied colour seen over mid grey (so an edge against a transparent
 * film shows in alpha too): sqrt of the linear luma, clamped to [0, 1]. */
float luma(vec4 c)
{
  float y = dot(c.rgb, vec3(0.299, 0.587, 0.114)) + 0.5 * (1.0 - c.a);
  return sqrt(clamp(y, 0.0, 1.0));
}

float luma_at(ivec2 p, ivec2 last)
{
  return luma(texelFetch(source, clamp(p, ivec2(0), last), 0));
}

void main()
{
#ifdef COPY_ONLY /* the first pass: the frame as it is, into the output */
  out_color = texelFetch(source, ivec2(gl_FragCoord.xy), 0);
#else
  ivec2 size = textureSize(source, 0);
  ivec2 last = size - 1;
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec2 rcp_frame = 1.0 / vec2(size);
  vec2 pos_m = (vec2(p) + 0.5) * rcp_frame;

  vec4 color_m = texelFetch(source, p, 0);
  float luma_m = luma(color_m);
  float luma_s = luma_at(p + ivec2(0, -1), last);
  float luma_e = luma_at(p + ivec2(1, 0), last);
  float luma_n = luma_at(p + ivec2(0, 1), last);
  float luma_w = luma_at(p + ivec2(-1, 0), last);

  float range_max = max(max(luma_n, luma_w), max(luma_e, max(luma_s, luma_m)));
  float range_min = min(min(luma_n, luma_w), min(luma_e, min(luma_s, luma_m)));
  float range = range_max - range_min;
  if (range < max(EDGE_THRESHOLD_MIN, range_max * EDGE_THRESHOLD)) {
    discard; /* the copy stays; llvmpipe skips the rest for a block of pixels all discarded (an `if`
              * alone runs both sides there), which makes the pass cost the edges, not the frame */
  }

  float luma_nw = luma_at(p + ivec2(-1, 1), last);
  float luma_se = luma_at(p + ivec2(1, -1), last);
  float luma_ne = luma_at(p + ivec2(1, 1), last);
  float luma_sw = luma_at(p + ivec2(-1, -1), last);

  /* Horizontal or vertical edge: second differences across each axis. */
  float edge_horz = abs(luma_nw + luma_sw - 2.0 * luma_w) + 2.0 * abs(luma_n + luma_s - 2.0 * luma_m) +
                    abs(luma_ne + luma_se - 2.0 * luma_e);
  float edge_vert = abs(luma_sw + luma_se - 2.0 * luma_s) + 2.0 * abs(luma_w + luma_e - 2.0 * luma_m) +
                    abs(luma_nw + luma_ne - 2.0 * luma_n);
  bool horz_span = edge_horz >= edge_vert;

  /* Sub-pixel blend from the 3x3 low-pass. */
  float subpix_a = 2.0 * (luma_n + luma_s + luma_w + luma_e) + (luma_nw + luma_sw + luma_ne + luma_se);
  float subpix_c = clamp(abs(subpix_a / 12.0 - luma_m) / range, 0.0, 1.0);
  float subpix_h = (-2.0 * subpix_c + 3.0) * subpix_c * subpix_c;
  subpix_h = subpix_h * subpix_h * SUBPIX;

  /* The side of the edge: the neighbour across it with the larger gradient. */
  float luma_neg = horz_span ? luma_s : luma_w;
  float luma_pos = horz_span ? luma_n : luma_e;
  float gradient_neg = luma_neg - luma_m;
  float gradient_pos = luma_pos - luma_m;
  bool pair_neg = abs(gradient_neg) >= abs(gradient_pos);
  float gradient_scaled = 0.25 * max(abs(gradient_neg), abs(gradient_pos));
  float length_sign = horz_span ? rcp_frame.y : rcp_frame.x;
  length_sign = pair_neg ? -length_sign : length_sign;
  float luma_pair = 0.5 * (luma_m + (pair_neg ? luma_neg : luma_pos));

  /* Walk both ways along the edge, half a texel towards the paired neighbour, until the
   * bilinear luma there leaves the edge's average by a quarter of the gradient. */
  vec2 pos_b = pos_m;
  vec2 step_dir = horz_span ? vec2(rcp_frame.x, 0.0) : vec2(0.0, rcp_frame.y);
  if (horz_span) {
    pos_b.y += 0.5 * length_sign;
  }
  else {
    pos_b.x += 0.5 * length_sign;
  }
  vec2 pos_n = pos_b - step_dir * STEPS[0];
  vec2 pos_p = pos_b + step_dir * STEPS[0];
  float end_n = luma(texture(source, pos_n)) - luma_pair;
  float end_p = luma(texture(source, pos_p)) - luma_pair;
  bool done_n = abs(end_n) >= gradient_scaled;
  bool done_p = abs(end_p) >= gradient_scaled;
  /* As FXAA 3.11: each later step moves the walks not done yet, then samples, except the last
   * step, which only moves (the edge is taken to end beyond it). */
  for (int i = 1; i < STEP_COUNT; i++) {
    if (done_n && done_p) {
      break;
    }
    if (!done_n) {
      pos_n -= step_dir * STEPS[i];
    }
    if (!done_p) {
      pos_p += step_dir * STEPS[i];
    }
    if (i == STEP_COUNT - 1) {
      break;
    }
    if (!done_n) {
      end_n = luma(texture(source, pos_n)) - luma_pair;
      done_n = abs(end_n) >= gradient_scaled;
    }
    if (!done_p) {
      end_p = luma(texture(source, pos_p)) - luma_pair;
      done_p = abs(end_p) >= gradient_scaled;
    }
  }

  float dst_n = horz_span ? pos_m.x - pos_n.x : pos_m.y - pos_n.y;
  float dst_p = horz_span ? pos_p.x - pos_m.x : pos_p.y - pos_m.y;
  bool luma_m_below = luma_m - luma_pair < 0.0;
  bool good_span = dst_n < dst_p ? ((end_n < 0.0) != luma_m_below) : ((end_p < 0.0) != luma_m_below);
  float pixel_offset = good_span ? 0.5 - min(dst_n, dst_p) / (dst_n + dst_p) : 0.0;
  float offset = max(pixel_offset, subpix_h);

  vec2 pos_f = pos_m;
  if (horz_span) {
    pos_f.y += offset * length_sign;
  }
  else {
    pos_f.x += offset * length_sign;
  }
  out_color = texture(source, pos_f);
#endif
}
