"""Effects: each module declares its shaders, the passes it adds to a frame, and its reference."""

from . import blur, lit, wave, widgets, wireframe

# Order is draw order: each effect adds its passes to the frame graph in turn.
EFFECTS = (wave, lit, wireframe, blur, widgets)
