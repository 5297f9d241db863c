"""What talks to Blender's UI and runtime: the render engine, settings, panels, operators, handlers, the GPU context."""
