"""Each sample's camera and objects: depth of field and motion blur from the frame's samples.

A frame of N samples already draws N jittered images and averages them (render/sampling.py). With the
camera's Depth of Field on, each sample also looks through its own point of the aperture (the thin lens
of scene/camera.py, points from effects/sampling/camera_samples.py); with Motion Blur on in a render,
each sample is also drawn at its own time of the shutter: every moving object at its interpolated
transform (scene/motion.py), the camera too, and each effect whose per-object state follows the clock
(the wave: `state_at`) at that time. What changes per sample is only what the frame's uniform blocks
say of the camera and of those objects; everything else stays once a frame.

One sample is the frame without sampling, to the bit: a pinhole at the frame's time (a warning says
depth of field and motion blur need more samples). Off, both leave every matrix as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .. import effects
from ..draw.composition import composition
from ..draw.frame_graph import SampleCamera
from ..effects.sampling import jittered
from ..effects.sampling.camera_samples import lens_points, sample_eye, shutter_uniforms, thin_lens
from ..scene.motion import TransformBatch
from ..scene.snapshot import all_objects, normal_matrix


@dataclass(frozen=True, eq=False)
class FrameSamples:
    """What a frame's samples vary besides the jitter, made once a frame: the lens (None: a pinhole),
    the shutter (None: no motion blur), the camera's and the objects' motion, and the objects whose
    effects' state follows the clock (by DrawObject.index)."""

    total: int
    lens: object = None  # scene/camera.py Lens
    shutter: object = None  # scene/motion.py Shutter
    camera_motion: object = None  # TransformSteps of the camera's world matrix
    moving: dict = field(default_factory=dict)  # object index -> TransformSteps
    timed: dict = field(default_factory=dict)  # object index -> the effects whose state_at follows the clock
    batch: object = None  # the moving objects' TransformBatch, in the order of `moving`

    @property
    def changing(self) -> frozenset:
        """The objects drawn differently from one sample to the next (a shadow map of them is per sample)."""
        return frozenset(self.moving) | frozenset(self.timed)

    @property
    def varies(self) -> bool:
        return self.lens is not None or self.shutter is not None


def frame_stats(samples: FrameSamples, snapshot) -> dict:
    """The stats' `camera_effects`: what the frame's samples vary and what that cost once a frame."""
    motion = snapshot.motion
    return {"depth_of_field": samples.lens is not None, "motion_blur": samples.shutter is not None,
            "aperture_radius": samples.lens.radius if samples.lens is not None else 0.0,
            "focus_distance": samples.lens.focus if samples.lens is not None else None,
            "motion_steps": motion.shutter.steps if motion is not None else 0,
            "moving_objects": len(samples.moving), "timed_objects": len(samples.timed),
            "camera_moves": samples.camera_motion is not None,
            "deforming": list(motion.deforming) if motion is not None else [],
            "motion_ms": motion.ms if motion is not None else 0.0}


def frame_samples(snapshot, total: int, warnings: list) -> FrameSamples:
    """The frame's FrameSamples for `total` samples; a warning where a setting needs more than one."""
    lens, motion = snapshot.camera.lens, snapshot.motion
    if total <= 1:
        if snapshot.values.inspector.stage == "FINAL":  # (the inspector shows one sample on purpose)
            where = "Render" if snapshot.values.purpose == "RENDER" else "Viewport"
            if lens is not None:
                warnings.append(f"depth of field needs more than 1 sample (Sampling > {where}): drawn as a pinhole")
            if motion is not None:
                warnings.append(f"motion blur needs more than 1 sample (Sampling > {where}): drawn at the "
                                f"frame's time")
        return FrameSamples(max(total, 1))
    if motion is None:
        return FrameSamples(total, lens)
    objects = all_objects(snapshot)
    moving = {ob.index: ob.motion for ob in objects if ob.motion is not None}
    timed = {}
    hooks = [(e.name, e.hook("state_at")) for e in effects.EFFECTS if e.hook("state_at") is not None]
    seconds = motion.shutter.centre / motion.shutter.fps
    for ob in objects:
        names = tuple(name for name, hook in hooks if ob.motion_blur and hook(ob, seconds) is not None)
        if names:
            timed[ob.index] = names
    if not moving and not timed and motion.camera is None:
        return FrameSamples(total, lens)  # nothing moves: the frame as without motion blur, to the bit
    batch = TransformBatch.of(list(moving.values())) if moving else None
    return FrameSamples(total, lens, motion.shutter, motion.camera, moving, timed, batch)


@dataclass(frozen=True, eq=False)
class SampleView:
    """One sample: its camera (the frame context's SampleCamera), the frame block's camera position,
    and the objects it draws elsewhere than the frame's snapshot: index -> (model, normal matrix), and
    index -> the effects' part of its object block at the sample's time."""

    camera: SampleCamera
    eye: np.ndarray
    transforms: dict
    effect_blocks: dict


def sample_view(samples: FrameSamples, snapshot, index: int, offset, width: int, height: int) -> SampleView:
    """Sample `index` of the frame: jittered by `offset` pixels, through its lens point, at its time."""
    camera = snapshot.camera
    view, projection = camera.view, camera.projection
    eye = camera.towards_viewer if camera.is_orthographic else camera.position
    transforms, blocks, time, point = {}, {}, None, (0.0, 0.0)
    if samples.shutter is not None:
        time = float(samples.shutter.fractions(shutter_uniforms(index, 1, samples.total))[0])
        if samples.camera_motion is not None:
            view = np.linalg.inv(samples.camera_motion.at(time))
        if samples.batch is not None:
            for number, model in zip(samples.moving, samples.batch.at(time)):
                transforms[number] = (model, normal_matrix(model))
        if samples.timed:
            blocks = _effect_blocks(snapshot, samples, samples.shutter.frame_time(time) / samples.shutter.fps)
    if samples.lens is not None:
        point = tuple(lens_points(index, 1, samples.total, samples.lens)[0])
        view, projection = thin_lens(view, projection, samples.lens.focus, point)
    if samples.varies:
        eye = sample_eye(view, camera.is_orthographic, point, samples.lens.focus if samples.lens else 1.0)
    jittered_projection = jittered(projection, offset, width, height)
    view_projection = (jittered_projection @ view if samples.varies
                       else jittered(camera.view_projection, offset, width, height))  # as it always was
    sample = SampleCamera(index, samples.total, view, jittered_projection, view_projection,
                          camera.projection, camera.view_projection, (float(offset[0]), float(offset[1])),
                          lens=point, time=time)
    return SampleView(sample, eye, transforms, blocks)


def _effect_blocks(snapshot, samples: FrameSamples, seconds: float) -> dict:
    """The effects' part of the object block of each timed object at `seconds`."""
    hooks = {e.name: e.hook("state_at") for e in effects.EFFECTS}
    objects = {ob.index: ob for ob in all_objects(snapshot)}
    blocks = {}
    for number, names in samples.timed.items():
        ob = objects[number]
        state = dict(ob.state)
        for name in names:
            state.update(hooks[name](ob, seconds) or {})
        blocks[number] = composition().object_floats(replace(ob, state=state))
    return blocks
