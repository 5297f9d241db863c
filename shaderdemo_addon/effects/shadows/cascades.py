"""Cascaded shadow maps for suns: the sun's maps fitted to what the camera sees.

The camera's view range is clipped to the receivers' bounds (so a camera whose far clip is
1 km above a 50-unit floor spends no texels beyond the floor) and split into 1-4 cascades by
the practical split scheme (a lambda-weighted mix of logarithmic and uniform splits; an
orthographic view, whose texels cost the same on screen at any distance, gets one). Each
cascade is an orthographic map along the sun of the part of its slice of the view frustum that
holds receivers, with the depth range stretched towards the sun to hold every caster that can
shadow it. A cascade's size is rounded up to a step of 2^(1/8) and its centre snapped to whole
texels of a light-space grid anchored at the world origin, so a moving camera moves the map by
whole texels and the shadows do not shimmer. A band at the end of each cascade fades into the
next one (the next cascade's slice starts at the band).

Everything here is float64 numpy; effects/shadows/ turns the fits into maps and passes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# Corners of a hexahedron are indexed 4 ix + 2 iy + iz (as DrawObject.world_bounds orders them).
EDGES = np.array([(0, 1), (2, 3), (4, 5), (6, 7), (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7)])
FACES = np.array([(0, 1, 3, 2), (4, 5, 7, 6), (0, 1, 5, 4), (2, 3, 7, 6), (0, 2, 6, 4), (1, 3, 7, 5)])
SIZE_STEPS_PER_OCTAVE = 8  # cascade sizes are rounded up to 2^(k/8): unchanged by small camera moves
SNAP = True  # whole-texel centres and stepped sizes; False only to measure the shimmer they prevent


@dataclass
class CascadeFit:
    """One cascade: its light view-projection and what the shader and the stats need of it."""

    index: int
    view_projection: np.ndarray  # world -> clip (orthographic along the sun)
    near: float  # along the light's travel, from the light-space origin
    far: float
    world_size: float  # side of the square map, world units
    texel_world: float
    start: float  # view distance where it begins (the previous cascade's blend band included)
    end: float  # view distance where it ends
    blend: float  # width of the band before `end` that fades into the next cascade (0 for the last)
    rect: tuple  # (left, bottom, right, top) in light space, for culling casters
    projection: np.ndarray = None  # light space -> clip (view_projection without the light's view)


def camera_depth_range(projection: np.ndarray) -> tuple[float, float]:
    """View distances (-z in view space) of the near and far clip planes of a projection; the far one
    infinite where the projection puts it there (a Clip Start 1e-6 of a Clip End of 100 is one in
    float32, as Blender makes the matrix)."""
    inverse = np.linalg.inv(projection)
    near, far = np.array([[0.0, 0.0, -1.0, 1.0], [0.0, 0.0, 1.0, 1.0]]) @ inverse.T
    with np.errstate(divide="ignore", invalid="ignore"):
        far_distance = -far[2] / far[3]
    return float(-near[2] / near[3]), float(far_distance) if far_distance > 0 and np.isfinite(far_distance) else math.inf


def frustum_slice(camera, start: float, end: float) -> np.ndarray:
    """(8, 3) world corners of the part of the camera's frustum between view distances start and end
    (corner 4 ix + 2 iy + iz: ix, iy the NDC side, iz 0 at `start`)."""
    inverse = np.linalg.inv(camera.projection)
    # the four corner lines through the near plane and NDC depth 0 (finite even when the far plane is not)
    ndc = np.array([[x, y, z, 1.0] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 0.0)])
    view = ndc @ inverse.T
    view = view[:, :3] / view[:, 3:]
    near_points, far_points = view[0::2], view[1::2]
    near_depth, far_depth = -near_points[:, 2:], -far_points[:, 2:]
    span = np.where(np.abs(far_depth - near_depth) > 1e-30, far_depth - near_depth, 1e-30)
    corners = np.empty((8, 3))
    for iz, depth in enumerate((start, end)):
        corners[iz::2] = near_points + (far_points - near_points) * (depth - near_depth) / span
    to_world = np.linalg.inv(camera.view)
    return corners @ to_world[:3, :3].T + to_world[:3, 3]


def solid_boxes(corners: np.ndarray) -> np.ndarray:
    """(N, 8, 3) parallelepipeds from (N, 8, 3) box corners, flat ones (a floor) given a thickness of
    1e-4 of their size, so that every face has a plane."""
    corners = np.asarray(corners, dtype=np.float64).reshape(-1, 8, 3)
    origin = corners[:, 0]
    edges = np.stack([corners[:, 4] - origin, corners[:, 2] - origin, corners[:, 1] - origin], axis=1)  # (N, 3, 3)
    lengths = np.linalg.norm(edges, axis=-1)
    size = np.maximum(lengths.max(axis=1), 1e-9)
    thin = lengths < 1e-4 * size[:, None]
    if thin.any():
        for box in np.nonzero(thin.any(axis=1))[0]:
            axes = edges[box].copy()
            for axis in np.nonzero(thin[box])[0]:
                others = [axes[k] for k in range(3) if k != axis and not thin[box, k]]
                if len(others) == 2:
                    direction = np.cross(others[0], others[1])
                else:  # a line or a point: any axes orthogonal to what there is
                    direction = np.eye(3)[axis]
                direction = direction / max(np.linalg.norm(direction), 1e-30)
                axes[axis] = direction * 1e-4 * size[box]
                origin[box] = origin[box] - axes[axis] / 2
            edges[box] = axes
    bits = np.array([[ix, iy, iz] for ix in (0, 1) for iy in (0, 1) for iz in (0, 1)], dtype=np.float64)
    return origin[:, None, :] + bits @ edges


def _planes(hexahedra: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outward unit normals (N, 6, 3) and offsets (N, 6): inside is normal . p <= offset."""
    faces = hexahedra[:, FACES]  # (N, 6, 4, 3)
    normal = np.cross(faces[:, :, 2] - faces[:, :, 0], faces[:, :, 3] - faces[:, :, 1])
    normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-300)
    face_centre = faces.mean(axis=2)
    centre = hexahedra.mean(axis=1, keepdims=True)
    outward = np.sign(np.sum(normal * (face_centre - centre), axis=-1, keepdims=True))
    normal *= np.where(outward == 0, 1.0, outward)
    return normal, np.sum(normal * face_centre, axis=-1)


def _inside(points: np.ndarray, normal: np.ndarray, offset: np.ndarray, tolerance: np.ndarray) -> np.ndarray:
    """points (N, K, 3) against the planes of N hexahedra: (N, K) inside (within tolerance (N,))."""
    signed = points @ normal.transpose(0, 2, 1) - offset[:, None, :]  # batched matmul: faster than einsum here
    return np.all(signed <= tolerance[:, None, None], axis=-1)


def _edge_plane_points(corners: np.ndarray, normal: np.ndarray, offset: np.ndarray) -> np.ndarray:
    """Where the edges of hexahedra (N, 8, 3) cross the planes (N, 6) of others: (N, 12 x 6, 3), NaN where
    an edge does not cross."""
    a, b = corners[:, EDGES[:, 0]], corners[:, EDGES[:, 1]]  # (N, 12, 3)
    sa = a @ normal.transpose(0, 2, 1) - offset[:, None, :]
    sb = b @ normal.transpose(0, 2, 1) - offset[:, None, :]
    crosses = (sa * sb) < 0
    t = np.where(crosses, sa / np.where(crosses, sa - sb, 1.0), np.nan)  # (N, 12, 6)
    points = a[:, :, None, :] + t[..., None] * (b - a)[:, :, None, :]
    return points.reshape(len(corners), -1, 3)


def clip_boxes(slice_corners: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    """(K, 3) vertices of the intersections of one convex hexahedron (a frustum slice) with each box
    (N, 8, 3): corners of each inside the other, and edges of each crossing faces of the other."""
    slice_normal, slice_offset = _planes(slice_corners[None])
    if len(boxes):  # cheap rejects first: boxes wholly outside one face of the slice, or off its bounds
        margin = 1e-9 * (np.abs(slice_corners).max() + 1e-30)
        outside = np.any(np.all(boxes @ slice_normal[0].T - slice_offset[0] > margin, axis=1), axis=1)
        low, high = slice_corners.min(axis=0) - margin, slice_corners.max(axis=0) + margin
        outside |= np.any(boxes.max(axis=1) < low, axis=1) | np.any(boxes.min(axis=1) > high, axis=1)
        boxes = boxes[~outside]
    if len(boxes) == 0:
        return np.zeros((0, 3))
    count = len(boxes)
    frustum = np.broadcast_to(slice_corners, (count, 8, 3))
    box_normal, box_offset = _planes(boxes)
    slice_normal = np.broadcast_to(slice_normal, (count, 6, 3))
    slice_offset = np.broadcast_to(slice_offset, (count, 6))
    scale = np.maximum(np.abs(boxes).max(axis=(1, 2)), np.abs(slice_corners).max()) + 1e-30
    tolerance = 1e-9 * scale
    candidates = []
    # a point on an edge of one solid lies in that solid: it need only be inside the other
    for points, normal, offset in (
            (frustum, box_normal, box_offset),  # slice corners inside each box
            (boxes, slice_normal, slice_offset),  # box corners inside the slice
            (_edge_plane_points(frustum, box_normal, box_offset), box_normal, box_offset),  # slice edges x box faces
            (_edge_plane_points(boxes, slice_normal, slice_offset), slice_normal, slice_offset)):  # and back
        keep = np.isfinite(points).all(axis=-1) & _inside(np.nan_to_num(points), normal, offset, tolerance)
        candidates.append(points[keep])
    return np.concatenate(candidates)


def practical_splits(near: float, far: float, count: int, weight: float) -> np.ndarray:
    """count + 1 view distances from near to far: lambda x logarithmic + (1 - lambda) x uniform
    (Zhang et al.'s practical split scheme)."""
    i = np.arange(count + 1) / count
    log_near = max(near, far * 1e-6, 1e-9)
    logarithmic = log_near * (far / log_near) ** i
    uniform = near + (far - near) * i
    splits = weight * logarithmic + (1.0 - weight) * uniform
    splits[0], splits[-1] = near, far
    return splits


def quantised_size(extent: float) -> float:
    """`extent` rounded up to the next 2^(k / SIZE_STEPS_PER_OCTAVE)."""
    extent = max(extent, 1e-9)
    return 2.0 ** (math.ceil(math.log2(extent) * SIZE_STEPS_PER_OCTAVE - 1e-9) / SIZE_STEPS_PER_OCTAVE)


def _orthographic(left, right, bottom, top, near, far) -> np.ndarray:
    m = np.eye(4)
    m[0, 0], m[1, 1], m[2, 2] = 2 / (right - left), 2 / (top - bottom), -2 / (far - near)
    m[0, 3], m[1, 3], m[2, 3] = -(right + left) / (right - left), -(top + bottom) / (top - bottom), \
        -(far + near) / (far - near)
    return m


def view_distance(camera, points: np.ndarray) -> np.ndarray:
    """View distance (-z in view space) of world points: what the cascades are split by."""
    return -(points @ camera.view[2, :3] + camera.view[2, 3])


def visible_range(camera, receiver_boxes: np.ndarray, max_distance: float = 0.0) -> tuple[float, float] | None:
    """(near, far) view distances of the receivers the camera can see, or None when it sees none."""
    near, far = camera_depth_range(camera.projection)
    if max_distance > 0.0:
        far = min(far, max_distance)
    if not np.isfinite(far) and len(receiver_boxes):  # a far plane at infinity: the farthest receiver's corner
        far = max(float(view_distance(camera, receiver_boxes.reshape(-1, 3)).max()), near) * 1.01 + 1e-6
    if not (far > near):
        return None
    points = clip_boxes(frustum_slice(camera, near, far), receiver_boxes)
    if len(points) == 0:
        return None
    depth = view_distance(camera, points)
    low, high = max(near, float(depth.min())), min(far, float(depth.max()))
    if not np.isfinite([low, high]).all():
        return None
    return low, max(high, low + 1e-6 * max(abs(low), 1.0))


def fit_cascades(camera, light_view: np.ndarray, receiver_boxes: np.ndarray, caster_corners: np.ndarray,
                 count: int, weight: float, blend: float, resolution: int, pad_texels: float,
                 max_distance: float = 0.0) -> list[CascadeFit]:
    """The sun's cascades for this camera; [] when the camera sees no receiver.

    light_view: world -> light space (looking along the light, rotation only, so its grid is
    anchored at the world origin). pad_texels: texels kept free around the receivers (filter
    taps and normal offset stay inside the map)."""
    visible = visible_range(camera, receiver_boxes, max_distance)
    if visible is None:
        return []
    near, far = visible
    splits = practical_splits(near, far, count, weight)
    bands = [blend * (splits[i + 1] - splits[i]) if i < count - 1 else 0.0 for i in range(count)]
    rotation, translation = light_view[:3, :3], light_view[:3, 3]
    casters = caster_corners.reshape(-1, 8, 3) @ rotation.T + translation  # light space, (M, 8, 3)
    caster_low, caster_high = casters[..., :2].min(axis=1), casters[..., :2].max(axis=1)
    caster_depth = -casters[..., 2]  # distance along the light's travel
    fits = []
    for index in range(count):
        start = splits[index] - (bands[index - 1] if index else 0.0)
        end = splits[index + 1]
        corners = frustum_slice(camera, start, end)
        points = clip_boxes(corners, receiver_boxes)
        if len(points) == 0:  # nothing receives in this slice: fit the slice itself (nothing will look it up)
            points = corners
        local = points @ rotation.T + translation
        low, high = local[:, :2].min(axis=0), local[:, :2].max(axis=0)
        size = float((high - low).max()) * resolution / max(resolution - 2.0 * pad_texels, 1.0)
        size = quantised_size(size) if SNAP else max(size, 1e-9)
        texel = size / resolution
        centre = (low + high) / 2.0
        if SNAP:
            centre = np.floor(centre / texel + 0.5) * texel  # whole texels of a world-anchored grid
        left, bottom = centre - size / 2.0
        right, top = centre + size / 2.0
        overlaps = np.all((caster_high >= (left, bottom)) & (caster_low <= (right, top)), axis=1)
        receiver_depth = -local[:, 2]
        deepest = float(receiver_depth.max())
        nearest = min(float(receiver_depth.min()), float(caster_depth[overlaps].min()) if overlaps.any() else np.inf)
        margin = 2.0 * texel + 1e-4 * max(deepest - nearest, 1e-6)
        near_plane = math.floor((nearest - margin) / texel) * texel  # whole texels: steadier cache keys
        far_plane = math.ceil((deepest + margin) / texel) * texel
        projection = _orthographic(left, right, bottom, top, near_plane, far_plane)
        fits.append(CascadeFit(
            index=index, view_projection=projection @ light_view, near=near_plane, far=far_plane, world_size=size,
            texel_world=texel, start=float(start), end=float(end), blend=float(bands[index]),
            rect=(float(left), float(bottom), float(right), float(top)), projection=projection))
    return fits


def caster_in_rect(corners: np.ndarray, light_view: np.ndarray, rect: tuple) -> bool:
    """Whether a caster's world box (8, 3) overlaps a cascade's light-space rectangle."""
    local = corners @ light_view[:3, :3].T + light_view[:3, 3]
    low, high = local[:, :2].min(axis=0), local[:, :2].max(axis=0)
    return bool(high[0] >= rect[0] and high[1] >= rect[1] and low[0] <= rect[2] and low[1] <= rect[3])
