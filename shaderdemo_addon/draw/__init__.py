"""GPU plumbing the effects draw with: the frame graph and its pooled targets, uniform packing,
full-screen passes, shader compiling and the shader cache, the per-frame shader-binding resync."""
