"""The frame's plan: what the frame computes from its snapshot, kept beside it, so the snapshot is
never changed after build_snapshot. The effects' plan hooks fill it before any pass is added (the
shadow maps this frame draws and reads, the surface outputs other effects read, the screen
outlines' palette slots); the inspector's passes record the stages it can show; planning and
passes add warnings; the render passes the frame is asked for (render_passes, from the view layer and
the inspector) and where the effects that make them leave them (pass_outputs)."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class FramePlan:
    shadow_maps: list = field(default_factory=list)  # effects/shadows ShadowMap, in slot order
    stages: list = field(default_factory=list)  # what the inspector can show (effects/inspector)
    surface_outputs: set = field(default_factory=set)  # lit's extra targets another effect reads this frame
    outline_ids: dict = field(default_factory=dict)  # object index -> screen-outline palette slot (edge_outline)
    render_passes: set = field(default_factory=set)  # pass names asked this frame (scene/render_passes.py)
    pass_outputs: list = field(default_factory=list)  # draw/pass_outputs.py PassOutput, as the effects made them
    world: object = None  # effects/world WorldLight: the World's maps (None: a uniform World)
    changing: frozenset = frozenset()  # objects drawn differently per sample (motion blur: render/sample_cameras.py)
    full_samples: list = field(default_factory=list)  # why an effect needs every pixel shaded per sample (a jitter of its own)
    filler_textures: dict = field(default_factory=dict)  # per-material textures a filler made (its cache's), by key
    samples: int = 1  # the frame's render samples (a dithered shadow is drawn again for each of several)
    draw_order: dict = field(default_factory=dict)  # surface pass -> objects it moved, its shader binds
    warnings: list = field(default_factory=list)

    def shadow_slot(self, light) -> int:
        """The shadow-map slot of a snapshot light (SunLight, LocalLight) this frame, -1 for none."""
        return next((m.slot for m in self.shadow_maps if m.source is light), -1)
