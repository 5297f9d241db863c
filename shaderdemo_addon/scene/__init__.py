"""From Blender's depsgraph to plain data: the boundary, the frame snapshot, meshes and their cache, tessellation."""
