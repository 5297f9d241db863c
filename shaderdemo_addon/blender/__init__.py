"""What talks to Blender's UI and runtime: the render engine, settings, panels, operators, handlers,
render_image, the GPU context."""

ENGINE_ID = "SHADERDEMO"  # the render engine's bl_idname (engine, render_image, gpu_context, panels)
