"""Tessellation: an object's triangles subdivided on the CPU before drawing (the subdivision itself
is scene/tessellation.py, applied by the snapshot within the scene's triangle budget); no pass of
its own."""
