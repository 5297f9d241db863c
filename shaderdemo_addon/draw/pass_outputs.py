"""A render pass for the compositor as a frame makes it: which frame-graph target holds it, which of
the target's components are its channels, and how a frame of several samples fills it
(render/sampling.py). Effects append them to the frame plan (plan.pass_outputs); the engine writes
each into the Render Result (blender/engine.py)."""

from __future__ import annotations

from dataclasses import dataclass

# How several samples make the pass (render/sampling.py):
AVERAGE = "average"  # filtered like Combined: the mean of the samples (normals, mist, colours, coverage)
FIRST = "first"  # the first sample's value: depth, positions and indices are not averaged across edges
RESOLVED = "resolved"  # read after the samples are resolved (the image the blur reads)


@dataclass(frozen=True)
class PassOutput:
    name: str  # the Render Result's pass name ("Depth", "Combined_key", "Outline")
    target: str  # the frame-graph target that holds it
    components: tuple = (0, 1, 2, 3)  # the target's components, one per channel of the pass
    samples: str = AVERAGE
