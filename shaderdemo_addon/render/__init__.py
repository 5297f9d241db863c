"""From plain data to pixels: the renderer, the frame graph, uniform packing, shader loading and the full-screen helper."""
