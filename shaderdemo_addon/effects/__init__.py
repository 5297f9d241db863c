"""Effects: each module declares its shaders, the passes it adds to a frame, and its reference."""

from . import blur, cel, edge_outline, inspector, lit, outline, shadows, wave, widgets, wireframe

# Order is draw order: each effect adds its passes to the frame graph in turn.
EFFECTS = (wave, shadows, lit, cel, outline, edge_outline, wireframe, blur, widgets, inspector)
