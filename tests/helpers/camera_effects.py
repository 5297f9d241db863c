"""Depth of field and motion blur scenes built as a user builds them, and what is measured on their images:
the 10-90 % width of a defocused step edge against the thin lens's circle of confusion, and the smear of
a keyed moving box (its centroid and its length). Shared by tests/render/test_camera_effects.py and
benchmarks/cycles_camera_effects.py (which renders the same scenes with Cycles)."""

from __future__ import annotations

import math

import bpy
import numpy as np

from shaderdemo_addon.effects.sampling import blackman_harris

from .scenes import link, material

LENS, SENSOR = 50.0, 36.0  # mm: Blender's default camera
EDGE_ROW_BAND = 8  # rows either side of the middle averaged for a profile


def perspective_camera(scene, fstop=None, focus=8.0, lens=LENS):
    """A perspective camera at the origin looking down -Z (+Y up), Depth of Field on at `fstop` (None: off)."""
    data = bpy.data.cameras.new("DofCamera")
    data.lens, data.sensor_width, data.sensor_fit = lens, SENSOR, "HORIZONTAL"
    data.clip_start, data.clip_end = 0.05, 200.0
    if fstop is not None:
        data.dof.use_dof = True
        data.dof.aperture_fstop = fstop
        data.dof.focus_distance = focus
    camera = link(scene, "DofCamera", data)
    scene.camera = camera
    return camera


def unlit(ob):
    ob.shaderdemo.shading_model = "UNLIT"
    return ob


def quad(scene, name, x0, x1, y0, y1, z, color=(1.0, 1.0, 1.0, 1.0)):
    """A flat quad of the rectangle [x0, x1] x [y0, y1] at height z, facing +Z, unlit."""
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)], [], [(0, 1, 2, 3)])
    mesh.materials.append(material(name, color))
    return unlit(link(scene, name, mesh))


def edge_scene(scene, size, depth, fstop=0.4, focus=8.0):
    """A white half-plane x > 0 at `depth` in front of a perspective camera: a vertical step edge down the
    image's middle column."""
    scene.render.resolution_x = scene.render.resolution_y = size
    camera = perspective_camera(scene, fstop, focus)
    reach = depth * 4.0
    quad(scene, f"Edge{depth:g}", 0.0, reach, -reach, reach, -depth)
    return camera


def coc_pixels(depth, fstop, focus, size, lens=LENS):
    """The thin lens's circle of confusion radius in pixels (Cycles' aperture: lens / 2 f-stop, the lens
    in mm as 1/1000 scene unit): R |1/depth - 1/focus| tangent units, x pixels per tangent unit."""
    radius = lens * 1e-3 / (2.0 * fstop)
    return radius * abs(1.0 / depth - 1.0 / focus) * size * lens / SENSOR


def edge_profile(image, channel=0, background=None, foreground=None):
    """(normalised profile along x of the middle rows, 0 background .. 1 foreground)."""
    h = image.shape[0]
    rows = image[h // 2 - EDGE_ROW_BAND:h // 2 + EDGE_ROW_BAND, :, channel].astype(np.float64).mean(axis=0)
    low = rows[:4].mean() if background is None else background
    high = rows[-4:].mean() if foreground is None else foreground
    return (rows - low) / (high - low)


def edge_band(image, channel=0):
    """The middle rows (as edge_profile averages them), each normalised by the row band's own ends."""
    h = image.shape[0]
    rows = image[h // 2 - EDGE_ROW_BAND:h // 2 + EDGE_ROW_BAND, :, channel].astype(np.float64)
    low, high = rows[:, :4].mean(), rows[:, -4:].mean()
    return (rows - low) / (high - low)


def width_10_90(profile) -> float:
    """The 10-90 % width of a rising edge in pixels (linear between pixel centres)."""
    p = np.maximum.accumulate(np.asarray(profile, dtype=np.float64))
    xs = np.arange(len(p)) + 0.5
    return float(np.interp(0.9, p, xs) - np.interp(0.1, p, xs))


def reference_profile(coc_px, size, filter_size=1.5, steps=4001):
    """float64 profile of the edge at pixel centres: the step blurred by the aperture's disk (radius
    coc_px, its x marginal) and the film's Blackman-Harris filter (radius filter_size), the edge at the
    image's middle."""
    reach = coc_px + filter_size + 2.0
    u = np.linspace(-reach, reach, steps)
    du = u[1] - u[0]
    density = np.zeros_like(u)
    if filter_size > 0:
        inside = np.abs(u) < filter_size
        density[inside] = blackman_harris(0.5 + u[inside] / (2.0 * filter_size))
    else:
        density[np.argmin(np.abs(u))] = 1.0
    if coc_px > 1e-6:
        disk = np.where(np.abs(u) < coc_px, np.sqrt(np.clip(1.0 - (u / coc_px) ** 2, 0.0, 1.0)), 0.0)
        density = np.convolve(density, disk, mode="same")
    density /= density.sum()
    cdf = np.cumsum(density) - 0.5 * density
    xs = np.arange(size) + 0.5 - size / 2.0
    # a pixel at x sees the plane wherever x + offset > 0: the probability offset > -x
    return 1.0 - np.interp(-xs, u, cdf, left=0.0, right=1.0) + 0.0 * du


def moving_box_scene(scene, size, speed_px, width_px=8, frame=2, shutter=0.5, position="CENTER"):
    """An orthographic camera over a white unlit box (`width_px` wide, tall) that moves +x `speed_px`
    pixels per frame (linear keys), drawn at `frame`; motion blur on with `shutter` frames at `position`.
    Returns (camera, box, pixel size in scene units)."""
    scene.render.resolution_x = scene.render.resolution_y = size
    data = bpy.data.cameras.new("BoxCamera")
    data.type, data.ortho_scale = "ORTHO", float(size)  # one scene unit a pixel
    camera = link(scene, "BoxCamera", data)
    camera.location = (0.0, 0.0, 10.0)
    scene.camera = camera
    box = quad(scene, "Mover", -width_px / 2.0, width_px / 2.0, -size / 4.0, size / 4.0, 0.0)
    for key_frame in (frame - 2, frame + 2):
        box.location.x = speed_px * (key_frame - frame)
        box.keyframe_insert("location", index=0, frame=key_frame)
    for curve in _fcurves(box):
        for point in curve.keyframe_points:
            point.interpolation = "LINEAR"
    scene.frame_set(frame)
    scene.render.use_motion_blur = True
    scene.render.motion_blur_shutter = shutter
    scene.render.motion_blur_position = position
    return camera, box, 1.0


def _fcurves(ob):
    """The object's F-curves (5.0 keeps them in a layered action's channelbag)."""
    action = ob.animation_data.action
    curves = getattr(action, "fcurves", None)
    if curves is not None and len(curves):
        return list(curves)
    found = []
    for layer in getattr(action, "layers", ()):
        for strip in layer.strips:
            for bag in strip.channelbags:
                found.extend(bag.fcurves)
    return found


def smear(image, channel=0, background=None):
    """(centroid x, length) of the moving box's smear along the middle rows, in pixels from the image's
    middle: the profile taken as a distribution whose variance is the box's (width^2/12), the motion's
    (length^2/12) and the film filter's, added."""
    h, w = image.shape[:2]
    rows = image[h // 2 - EDGE_ROW_BAND:h // 2 + EDGE_ROW_BAND, :, channel].astype(np.float64).mean(axis=0)
    low = np.median(rows) if background is None else background
    weight = np.clip(rows - low, 0.0, None)
    xs = np.arange(w) + 0.5 - w / 2.0
    total = weight.sum()
    centre = float((weight * xs).sum() / total)
    variance = float((weight * (xs - centre) ** 2).sum() / total)
    return centre, variance, float(total / (1.0 - low) if background is None else total)


def smear_length(variance, width_px, filter_size=1.5) -> float:
    """The motion's length from a smear's variance: variance - box - film filter (std 0.2770 x radius)."""
    rest = variance - width_px ** 2 / 12.0 - (0.2770 * filter_size) ** 2
    return math.sqrt(max(12.0 * rest, 0.0))
