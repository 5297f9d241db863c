"""Where each sample's camera is on the lens and in the shutter: depth of field and motion blur from the
samples a frame already draws (render/sample_cameras.py uses these).

The lens: sample k of a frame of N looks through point order[k] of a golden-angle (Vogel) spiral of N
points on the unit disk (radius sqrt((i + 0.5) / N), angle i x 137.5 degrees), order[] sorting the
spiral's indices by their base-2 radical inverse, so the first few samples of a viewport's sum or of a
cancelled F12 already spread over the whole aperture. A polygonal aperture takes the same points through
an area-preserving map of the disk onto the polygon (Cycles' blades: corners on the unit circle, the
middle of side k at angle rotation + 2 pi k / blades); `aperture_ratio` then divides x. Measured
against a 400k-point reference on a defocused edge seen through the 1.5-pixel film filter (the pixel
jitter of effects/sampling, which these points do not follow), the mean RMS error of the edge's profile
at 8 / 16 / 32 samples is 0.043 / 0.028 / 0.020 this way, 0.054 / 0.034 / 0.024 with the R2 sequence
and 0.071 / 0.049 / 0.030 with random points.

The shutter: sample k's time is stratum order[k] of N equal strata, taken at its middle, order[] sorting
by the base-7 radical inverse (base 2 put the strata in step with the pixel jitter's base-2 x: a moving
edge's profile error 0.030 at 32 samples against 0.016), then through the shutter curve's inverse
distribution (scene/motion.py: Shutter.fractions).

thin_lens: the sample's view moves the eye to the lens point (a translation in view space) and its
projection shears so the focus plane keeps its place on the image (an off-axis frustum): a point at
view depth d moves by lens x (1 - d / focus) in view units, which is Cycles' ray from the lens point
through the pixel's point on the focus plane; orthographic cameras shear the same way (Cycles 4.x-5.0:
the ray leaves the lens point on the camera plane towards the focus point). Depth stays the camera's, so
depth reconstruction (draw/depth_reconstruction.py) reads each sample's depth with its own matrices.
"""

from __future__ import annotations

import math

import numpy as np

from . import radical_inverse

GOLDEN_ANGLE = math.pi * (3.0 - math.sqrt(5.0))


def _order(total: int, base: int) -> np.ndarray:
    return np.argsort(radical_inverse(np.arange(total), base), kind="stable")


def disk_points(first: int, count: int, total: int) -> np.ndarray:
    """(count, 2) points of the unit disk for samples first .. first + count - 1 of `total`."""
    total = max(int(total), 1)
    index = _order(total, 2)[np.arange(first, first + count) % total].astype(np.float64)
    radius = np.sqrt((index + 0.5) / total)
    angle = index * GOLDEN_ANGLE
    return np.stack([radius * np.cos(angle), radius * np.sin(angle)], axis=1)


def polygon_points(disk: np.ndarray, blades: int, rotation: float) -> np.ndarray:
    """Disk points mapped onto the regular polygon inscribed in the unit circle (area-preserving: a
    uniform distribution stays uniform), sides facing rotation + 2 pi k / blades."""
    disk = np.asarray(disk, dtype=np.float64)
    half = math.pi / blades
    radius = np.hypot(disk[:, 0], disk[:, 1])
    angle = np.arctan2(disk[:, 1], disk[:, 0]) - rotation
    side = np.floor((angle + half) / (2.0 * half))
    local = angle - side * 2.0 * half  # in [-half, half): from the side's middle
    fraction = (local + half) / (2.0 * half)
    turned = np.arctan((2.0 * fraction - 1.0) * math.tan(half))  # same share of the side's triangle
    reach = math.cos(half) / np.cos(turned)
    direction = rotation + side * 2.0 * half + turned
    return np.stack([radius * reach * np.cos(direction), radius * reach * np.sin(direction)], axis=1)


def lens_points(first: int, count: int, total: int, lens) -> np.ndarray:
    """(count, 2) aperture points in scene units (the camera's x right, y up) of a scene/camera.py Lens."""
    points = disk_points(first, count, total)
    if lens.blades >= 3:
        points = polygon_points(points, lens.blades, lens.rotation)
    points[:, 0] /= lens.ratio
    return points * lens.radius


def shutter_uniforms(first: int, count: int, total: int) -> np.ndarray:
    """(count,) numbers in (0, 1): the middles of `total` equal strata, in base-7 radical-inverse order."""
    total = max(int(total), 1)
    return (_order(total, 7)[np.arange(first, first + count) % total] + 0.5) / total


def thin_lens(view: np.ndarray, projection: np.ndarray, focus: float, point) -> tuple[np.ndarray, np.ndarray]:
    """(view, projection) of a sample through aperture `point` (scene units, the camera's x and y) with the
    focus plane `focus` scene units in front: the eye moved onto the lens, the frustum sheared so the
    focus plane stays. A scaled camera's view units are converted by its view rows' lengths."""
    view = np.array(view, dtype=np.float64)
    scale = np.linalg.norm(view[:3, :3], axis=1)
    lx, ly = float(point[0]) * scale[0], float(point[1]) * scale[1]
    f = float(focus) * scale[2]
    view[0, 3] -= lx
    view[1, 3] -= ly
    sheared = np.array(projection, dtype=np.float64)
    sheared[:, 2] -= (lx / f) * sheared[:, 0] + (ly / f) * sheared[:, 1]
    return view, sheared


def sample_eye(view: np.ndarray, orthographic: bool, point=(0.0, 0.0), focus: float = 1.0) -> np.ndarray:
    """What the frame block's camera_position holds for a sample's view: the eye (perspective), or the
    unit world direction towards the viewer along this sample's rays (orthographic: from the focus
    point back to the lens point)."""
    to_world = np.linalg.inv(np.asarray(view, dtype=np.float64))
    if not orthographic:
        return to_world[:3, 3].copy()
    scale = np.linalg.norm(np.asarray(view, dtype=np.float64)[:3, :3], axis=1)
    towards = to_world[:3, :3] @ np.array([point[0] * scale[0], point[1] * scale[1], focus * scale[2]])
    return towards / max(float(np.linalg.norm(towards)), 1e-300)
