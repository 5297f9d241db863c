/* Uniform blocks shared by every pass (std140; packed by frame_data.py). */
#define MAX_SUNS 32

struct SunLight {
  vec4 direction; /* xyz: unit vector from the surface towards the light */
  vec4 color;     /* rgb: light colour x strength */
};

struct FrameData {
  mat4 view_projection;
  vec4 camera_position;
  vec4 ambient;        /* rgb: ambient floor */
  ivec4 counts;        /* x: number of suns, y: saturate (1) or HDR (0) */
  SunLight suns[MAX_SUNS];
};

struct ObjectData {
  mat4 model;
  mat4 normal_matrix;  /* inverse-transpose of the model matrix (upper 3x3 used) */
};
