"""Motion blur's data: the shutter a frame is exposed for, and the transforms of what moves during it.

Cycles' model, followed here (intern/cycles/blender/camera.cpp and object.cpp, kernel/camera/camera.h):
the shutter lasts `render.motion_blur_shutter` frames and is centred on the frame (CENTER), opens at
it (START) or closes at it (END); the scene is evaluated at 2^steps + 1 evenly spaced times across it
(`ob.cycles.motion_steps`, default 1: open, middle, close; the frame's largest), and a transform at
any other time is interpolated between the two nearest evaluated ones, decomposed as Cycles does
(translation and the symmetric scale-shear linearly, the rotation by quaternion slerp). A sample's time
in the shutter follows the shutter curve (`render.motion_blur_shutter_curve`: its inverse distribution,
from 256 values as Cycles' table). An object (or instancer) whose `ob.cycles.use_motion_blur` is off, and
every object of a frame drawn with one sample, is drawn as the frame's snapshot has it.

Only transforms are evaluated at the other times: a mesh is drawn with its shape at the frame (an
armature's or shape key's deformation is not blurred; the frame's stats say which objects deform
during the shutter). Evaluating the depsgraph at a sub-frame (RenderEngine.frame_set) and walking its
instances costs about 0.1 ms in a small scene, 20-30 ms with 1000 keyed objects; interpolating all
their transforms for one sample about 5 ms (benchmarks/cycles_camera_effects.py; docs/benchmarks.md).

The numbers (decompose, TransformSteps, shutter tables) are plain numpy; `gather` walks the depsgraph
at each time through the engine's frame_set, handed in as a MotionSource.
"""

from __future__ import annotations

import math
import time as clock
from dataclasses import dataclass, field

import numpy as np

from . import boundary

CURVE_POINTS = 256  # Cycles' RAMP_TABLE_SIZE: the shutter curve's values read
MAX_STEPS_SETTING = 5  # ob.cycles.motion_steps above this count as 5 (2^5 + 1 = 33 evaluated times)


@dataclass(frozen=True)
class MotionSource:
    """How a render evaluates the scene at another time: the engine's `frame_set(frame, subframe)`, the
    camera's world matrix at the current evaluation (`camera_world()`: a multiview view's own) and the
    camera object (its own motion blur setting)."""

    frame_set: object
    camera_world: object
    camera: object = None


@dataclass(frozen=True)
class Shutter:
    """One frame's shutter: `length` in frames, the frame time of its middle (`centre`), the scene's
    frames per second, `steps` evaluated times across it and the inverse distribution of the shutter
    curve (`table`: u in [0, 1] -> a time fraction in [0, 1], CURVE_POINTS values; None: flat)."""

    length: float
    centre: float
    fps: float
    steps: int = 3
    table: np.ndarray | None = None

    def step_times(self) -> np.ndarray:
        """The frame times the scene is evaluated at: open ... close, evenly spaced."""
        return self.frame_time(np.linspace(0.0, 1.0, self.steps))

    def frame_time(self, fraction) -> np.ndarray:
        """Frame time of a fraction of the shutter (0: it opens, 1: it closes)."""
        return self.centre + (np.asarray(fraction, dtype=np.float64) - 0.5) * self.length

    def fractions(self, u) -> np.ndarray:
        """Shutter fractions of uniform numbers u in [0, 1): the curve's inverse distribution."""
        u = np.asarray(u, dtype=np.float64)
        if self.table is None:
            return u
        return np.interp(u, np.linspace(0.0, 1.0, len(self.table)), self.table)


def shutter_table(values) -> np.ndarray | None:
    """The inverse distribution of the shutter curve's CURVE_POINTS values (clamped to >= 0): None for a
    flat curve or one with no area (then the shutter is flat)."""
    y = np.clip(np.nan_to_num(np.asarray(values, dtype=np.float64), nan=0.0, posinf=0.0), 0.0, None)
    if np.ptp(y) == 0.0 or y.sum() <= 0.0:
        return None
    x = np.linspace(0.0, 1.0, len(y))
    cdf = np.concatenate([[0.0], np.cumsum((y[1:] + y[:-1]) * 0.5 * np.diff(x))])
    cdf /= cdf[-1]
    levels = np.linspace(0.0, 1.0, len(y))
    keep = np.concatenate([[True], np.diff(cdf) > 0.0])  # a zero stretch of the curve is never exposed
    return np.interp(levels, cdf[keep], x[keep])


def read_shutter(scene, render, report: boundary.Report, steps: int = 3) -> Shutter | None:
    """The scene's shutter (through the boundary), None when motion blur is off or the shutter is 0."""
    values = boundary.Checked(render, "motion_blur", f"scene '{scene.name}' motion blur", report)
    if not values.use_motion_blur or values.motion_blur_shutter <= 0.0:
        return None
    length = float(values.motion_blur_shutter)
    time = boundary.Checked(scene, "time", f"scene '{scene.name}'", report)
    shift = {"START": 0.5, "END": -0.5}.get(values.motion_blur_position, 0.0) * length
    timing = boundary.render_settings(scene, report)
    fps = timing.fps / timing.fps_base
    table = None
    curve = getattr(render, "motion_blur_shutter_curve", None)
    if curve is not None and curve.curves:
        raw = [curve.evaluate(curve.curves[0], x) for x in np.linspace(0.0, 1.0, CURVE_POINTS)]
        raw_array = np.asarray(raw, dtype=np.float64)
        if not np.all(np.isfinite(raw_array)) or raw_array.min() < 0.0 or raw_array.max() <= 0.0:
            report.add(f"scene '{scene.name}' motion blur", "motion_blur_shutter_curve",
                       f"{raw_array.min():g}..{raw_array.max():g}", "is not a curve of finite values >= 0 with some area",
                       "a flat shutter used", used="flat")
        table = shutter_table(raw_array)
    return Shutter(length, time.frame_current + time.frame_subframe + shift, fps, steps, table)


# Transforms between evaluated times ---------------------------------------------------------------

def _quaternion(rotation: np.ndarray) -> np.ndarray:
    """(w, x, y, z) of a 3x3 rotation matrix."""
    m = rotation
    trace = m[0, 0] + m[1, 1] + m[2, 2]
    if trace > 0.0:
        s = 2.0 * math.sqrt(trace + 1.0)
        q = (0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s)
    else:
        i = int(np.argmax(np.diag(m)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 1e-300))
        q = [0.0, 0.0, 0.0, 0.0]
        q[0] = (m[k, j] - m[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (m[j, i] + m[i, j]) / s
        q[1 + k] = (m[k, i] + m[i, k]) / s
    q = np.asarray(q, dtype=np.float64)
    return q / np.linalg.norm(q)


def _rotation(q: np.ndarray) -> np.ndarray:
    w, x, y, z = q
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
                     [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
                     [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]])


def decompose(matrix) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(translation, rotation quaternion, symmetric scale-shear 3x3) of a 4x4 affine matrix, its 3x3 =
    rotation @ scale (the polar decomposition; a mirroring goes into the scale, as Cycles' does)."""
    matrix = np.asarray(matrix, dtype=np.float64)
    u, sigma, vt = np.linalg.svd(matrix[:3, :3])
    rotation = u @ vt
    if np.linalg.det(rotation) < 0.0:
        rotation = -rotation
    scale = rotation.T @ matrix[:3, :3]
    return matrix[:3, 3].copy(), _quaternion(rotation), scale


def _slerp(a: np.ndarray, b: np.ndarray, t: float) -> np.ndarray:
    cos = float(np.clip(np.dot(a, b), -1.0, 1.0))
    if cos > 0.9995:  # nearly parallel: the normalised linear blend is exact to float64
        q = a + t * (b - a)
        return q / np.linalg.norm(q)
    angle = math.acos(cos)
    return (math.sin((1.0 - t) * angle) * a + math.sin(t * angle) * b) / math.sin(angle)


@dataclass(frozen=True, eq=False)
class TransformSteps:
    """An object's (or the camera's) transform at the shutter's evenly spaced evaluated times,
    decomposed once a frame; `at(fraction)` interpolates it (Cycles' transform_motion_array_interpolate)."""

    translations: np.ndarray  # (steps, 3)
    rotations: np.ndarray  # (steps, 4) quaternions, each on the shorter arc from the one before
    scales: np.ndarray  # (steps, 3, 3)

    @classmethod
    def of(cls, matrices) -> "TransformSteps":
        parts = [decompose(m) for m in matrices]
        rotations = [parts[0][1]]
        for _, q, _ in parts[1:]:
            rotations.append(-q if np.dot(q, rotations[-1]) < 0.0 else q)
        return cls(np.array([p[0] for p in parts]), np.array(rotations), np.array([p[2] for p in parts]))

    def at(self, fraction: float) -> np.ndarray:
        """The 4x4 transform at a fraction of the shutter (0: open, 1: close)."""
        steps = len(self.translations)
        position = min(max(float(fraction), 0.0), 1.0) * (steps - 1)
        step = min(int(position), steps - 2)
        t = position - step
        out = np.eye(4)
        q = _slerp(self.rotations[step], self.rotations[step + 1], t)
        scale = (1.0 - t) * self.scales[step] + t * self.scales[step + 1]
        out[:3, :3] = _rotation(q) @ scale
        out[:3, 3] = (1.0 - t) * self.translations[step] + t * self.translations[step + 1]
        return out


@dataclass(frozen=True, eq=False)
class TransformBatch:
    """Many objects' TransformSteps (the same step count) stacked, interpolated at once: a sample's
    transforms of every moving object in one set of numpy operations (1000 objects: a few ms with their
    normal matrices, ~75 ms one TransformSteps.at at a time)."""

    translations: np.ndarray  # (objects, steps, 3)
    rotations: np.ndarray  # (objects, steps, 4)
    scales: np.ndarray  # (objects, steps, 3, 3)

    @classmethod
    def of(cls, steps: list) -> "TransformBatch":
        return cls(np.array([s.translations for s in steps]), np.array([s.rotations for s in steps]),
                   np.array([s.scales for s in steps]))

    def at(self, fraction: float) -> np.ndarray:
        """(objects, 4, 4) transforms at a fraction of the shutter, as TransformSteps.at."""
        count, steps = self.translations.shape[:2]
        position = min(max(float(fraction), 0.0), 1.0) * (steps - 1)
        step = min(int(position), steps - 2)
        t = position - step
        a, b = self.rotations[:, step], self.rotations[:, step + 1]
        cos = np.clip(np.einsum("ij,ij->i", a, b), -1.0, 1.0)
        angle = np.arccos(cos)
        sin = np.sin(angle)
        near = cos > 0.9995
        safe = np.where(near, 1.0, sin)
        wa = np.where(near, 1.0 - t, np.sin((1.0 - t) * angle) / safe)
        wb = np.where(near, t, np.sin(t * angle) / safe)
        q = wa[:, None] * a + wb[:, None] * b
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        w, x, y, z = q.T
        rotation = np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),
                             2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
                             2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], axis=1)
        scale = (1.0 - t) * self.scales[:, step] + t * self.scales[:, step + 1]
        out = np.zeros((count, 4, 4))
        out[:, :3, :3] = rotation.reshape(count, 3, 3) @ scale
        out[:, :3, 3] = (1.0 - t) * self.translations[:, step] + t * self.translations[:, step + 1]
        out[:, 3, 3] = 1.0
        return out


def steps_of(matrices) -> TransformSteps | None:
    """TransformSteps of evaluated matrices, None when they are all the same (nothing moves)."""
    first = matrices[0]
    if all(np.array_equal(first, m) for m in matrices[1:]) or not all(np.isfinite(m).all() for m in matrices):
        return None
    return TransformSteps.of(matrices)


# Walking the scene at the shutter's times ---------------------------------------------------------

def instance_key(instance) -> tuple:
    """What one object instance of a depsgraph walk is at every time of a frame (Cycles' ObjectKey)."""
    original = instance.object.original
    if not instance.is_instance:
        return (original.session_uid,)
    parent = instance.parent
    return (original.session_uid, parent.original.session_uid if parent is not None else 0,
            tuple(instance.persistent_id))


def motion_settings(original, report: boundary.Report) -> tuple[bool, int]:
    """(ob.cycles.use_motion_blur, ob.cycles.motion_steps) through the boundary; (True, 1) without the
    Cycles add-on's properties."""
    group = getattr(original, "cycles", None)
    if group is None or not hasattr(group, "use_motion_blur"):
        return True, 1

    def make():
        values = boundary.Checked(group, "object_motion", f"object '{original.name}' motion blur", report)
        return bool(values.use_motion_blur), int(values.motion_steps)

    return report.cached(("object_motion", original.as_pointer()), make)


def instance_motion(instance, report: boundary.Report) -> tuple[tuple, int]:
    """(instance_key, its motion steps setting, 0 when motion blur is off for it or its instancer)."""
    use, steps = motion_settings(instance.object.original, report)
    parent = instance.parent if instance.is_instance else None
    if parent is not None:
        parent_use, parent_steps = motion_settings(parent.original, report)
        use, steps = use and parent_use, max(steps, parent_steps)
    return instance_key(instance), (steps if use else 0)


def evaluated_steps(settings: int) -> int:
    """Cycles' count of evaluated times for a motion_steps setting: 2^steps + 1 (1 -> 3)."""
    return (2 << (min(max(int(settings), 1), MAX_STEPS_SETTING) - 1)) + 1


@dataclass
class Gathered:
    """What the walks at the shutter's times found: each wanted key's matrices (one per step, None where
    the instance was not there), the camera's, and the objects whose geometry changed with time."""

    matrices: dict = field(default_factory=dict)  # key -> [matrix or None per step]
    camera: list = field(default_factory=list)
    deforming: set = field(default_factory=set)  # original session_uids with a geometry update


def gather(depsgraph, source: MotionSource, shutter: Shutter, keys: set) -> Gathered:
    """Evaluate the scene at each of the shutter's step times (source.frame_set), record the matrices of
    the instances in `keys` and the camera's, then return the depsgraph to the frame it was at."""
    scene = depsgraph.scene_eval
    frame, subframe = int(scene.frame_current), float(scene.frame_subframe)
    found = Gathered(matrices={key: [] for key in keys})
    try:
        for time in shutter.step_times():
            whole = math.floor(time)
            source.frame_set(int(whole), float(time - whole))
            step = {}
            for instance in depsgraph.object_instances:
                key = instance_key(instance)
                if key in keys:
                    step[key] = np.array(instance.matrix_world, dtype=np.float64)
            for key, matrices in found.matrices.items():
                matrices.append(step.get(key))
            found.camera.append(np.array(source.camera_world(), dtype=np.float64))
            found.deforming.update(u.id.original.session_uid for u in depsgraph.updates
                                   if u.is_updated_geometry and u.id is not None)
    finally:
        source.frame_set(frame, subframe)
    return found


@dataclass(frozen=True, eq=False)
class FrameMotion:
    """A frame's motion blur: its shutter, the camera's transform across it (None: still), each moving
    object's (instance key -> TransformSteps) and the names of drawn objects whose geometry changes
    with time (drawn with the frame's shape)."""

    shutter: Shutter
    camera: TransformSteps | None = None
    objects: dict = field(default_factory=dict)
    deforming: tuple = ()
    ms: float = 0.0  # walking the scene at the shutter's times (the frame_set calls included)


def frame_motion(depsgraph, source: MotionSource, shutter: Shutter, objects, report: boundary.Report) -> FrameMotion:
    """Walk the scene at the shutter's times for the transforms of the drawn objects whose motion blur
    is on (an instance missing at a time keeps the frame's transform there, as in Cycles) and of the
    camera (unless its own motion blur is off); warn about those that deform."""
    blurred = [ob for ob in objects if ob.motion_blur]
    camera_steps = 0
    if source.camera is not None:
        use, setting = motion_settings(source.camera.original, report)
        camera_steps = setting if use else 0
    settings = [ob.motion_blur for ob in blurred] + ([camera_steps] if camera_steps else [])
    if not settings:
        return FrameMotion(shutter)
    shutter = Shutter(shutter.length, shutter.centre, shutter.fps, max(evaluated_steps(s) for s in settings),
                      shutter.table)
    start = clock.perf_counter()
    found = gather(depsgraph, source, shutter, {ob.instance for ob in blurred})
    ms = (clock.perf_counter() - start) * 1000.0
    moving = {}
    for ob in blurred:
        steps = steps_of([ob.model if m is None else m for m in found.matrices[ob.instance]])
        if steps is not None:
            moving[ob.instance] = steps
    deforming = tuple(dict.fromkeys(ob.name for ob in blurred if ob.key[1:2] and ob.key[1] in found.deforming))
    if deforming:
        shown = ", ".join(f"'{name}'" for name in deforming[:5]) + (", ..." if len(deforming) > 5 else "")
        report.warnings.append(f"motion blur: {shown} change shape during the shutter: drawn with the frame's "
                               f"shape (only transforms are blurred)")
    invertible = all(abs(np.linalg.det(m[:3, :3])) > 1e-30 for m in found.camera if np.isfinite(m).all())
    camera = steps_of(found.camera) if camera_steps and invertible else None
    if camera_steps and not invertible:
        report.warnings.append("motion blur: the camera's matrix is singular at a time of the shutter: "
                               "the camera is drawn as at the frame")
    return FrameMotion(shutter, camera, moving, deforming, ms)
