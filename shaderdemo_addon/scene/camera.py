"""The frame's camera as plain data: view and projection matrices and its thin lens, checked at the
boundary.

The lens is Cycles' (intern/cycles/blender/camera.cpp, kernel/camera/camera.h): with Camera > Depth of
Field on, the aperture's radius is lens / (2 f-stop) with the lens in mm taken as 1/1000 of a scene unit
(an orthographic camera: 1 / (2 f-stop) scene units), the f-stop never below 1e-5; the focus is a plane
`focus_distance` in front of the camera along its axis, or through the focus object (its bone's head with
`focus_subtarget`), |distance along the axis| (an object behind the camera focuses as far in front), at
least 1e-5; 0-2 blades are a round aperture, 3 or more a regular polygon turned by `aperture_rotation`;
`aperture_ratio` squeezes it horizontally (anamorphic bokeh). Cycles clears the camera's scale first.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import boundary
from .boundary import CAMERA_COMMON, CAMERA_FIELDS, Checked, UserError

MIN_FSTOP = 1.0e-5  # Cycles' floor: a huge aperture, still finite
MIN_FOCUS = 1.0e-5  # Cycles' floor of the focus distance


@dataclass(frozen=True)
class Lens:
    """A thin lens in scene units: the aperture's radius, the focus plane's distance along the view axis,
    its shape (0: round, else the blade count), the polygon's rotation (radians) and the anamorphic ratio."""

    radius: float
    focus: float
    blades: int = 0
    rotation: float = 0.0
    ratio: float = 1.0


@dataclass(frozen=True)
class CameraView:
    view: np.ndarray  # 4x4 world -> view
    projection: np.ndarray  # 4x4 view -> clip
    position: np.ndarray  # world-space eye position
    width: int
    height: int
    lens: Lens | None = None  # depth of field (None: a pinhole)
    report: object = None  # boundary.Report of what reading the lens replaced (the snapshot takes it in)

    @property
    def view_projection(self) -> np.ndarray:
        return self.projection @ self.view

    @property
    def is_orthographic(self) -> bool:
        return abs(self.projection[3, 3] - 1.0) < 1e-9 and abs(self.projection[3, 2]) < 1e-9

    @property
    def towards_viewer(self) -> np.ndarray:
        """World direction from the scene towards the eye (the view's +Z), for orthographic views."""
        z = np.linalg.inv(self.view)[:3, 2]
        return z / max(np.linalg.norm(z), 1e-30)


def camera_view_from_object(depsgraph, camera_eval, width: int, height: int, world=None,
                            shift_x: float | None = None) -> CameraView:
    """The camera's view: its own matrix_world and shift, or a multiview view's (`world` from
    RenderEngine.camera_model_matrix, `shift_x` from camera_shift_x: the stereo shift included)."""
    render = depsgraph.scene_eval.render
    camera_values(camera_eval, render)  # UserError for a camera that cannot make an image
    data = camera_eval.data
    if data.type == "PANO":
        raise boundary.UserError(f"camera '{camera_eval.name}' is panoramic ({panorama_kind(data)}): Shader Demo "
                                 f"draws perspective and orthographic cameras only")
    projection = np.array(camera_eval.calc_matrix_camera(
        depsgraph, x=width, y=height, scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y
    ), dtype=np.float64)
    if shift_x is not None and shift_x != data.shift_x:
        projection = shifted(projection, data, shift_x - data.shift_x)
    world = np.array(camera_eval.matrix_world if world is None else world, dtype=np.float64)
    report = boundary.Report()
    view = CameraView(
        view=np.linalg.inv(world), projection=projection,
        position=world[:3, 3].copy(), width=width, height=height,
        lens=lens_of(camera_eval, depsgraph, world, report), report=report,
    )
    check_view(view.view, view.projection, f"camera '{camera_eval.name}'")
    return view


def lens_of(camera_eval, depsgraph, world, report: boundary.Report) -> Lens | None:
    """The camera's thin lens (its depth of field, through the boundary: RULES["camera_dof"]), None when
    its Depth of Field is off; `world`: the camera's matrix this view (a multiview view's own)."""
    data = camera_eval.data
    dof = getattr(data, "dof", None)
    if dof is None or data.type not in ("PERSP", "ORTHO") or not dof.use_dof:
        return None
    values = Checked(dof, "camera_dof", f"camera '{camera_eval.name}' depth of field", report)
    fstop = max(float(values.aperture_fstop), MIN_FSTOP)
    size = 1.0 if data.type == "ORTHO" else float(data.lens) * 1e-3  # the lens passed camera_values
    radius = min(size / (2.0 * fstop), boundary.MAX_DISTANCE)
    if not radius >= 0.0:  # a viewport's camera whose lens no render checked (NaN): no depth of field
        return None
    focus = float(values.focus_distance)
    target = focus_point(dof, depsgraph, report, f"camera '{camera_eval.name}'")
    if target is not None:
        world = np.asarray(world, dtype=np.float64)
        axis = world[:3, 2] / max(float(np.linalg.norm(world[:3, 2])), 1e-300)
        focus = min(abs(float(np.dot(axis, world[:3, 3] - target))), boundary.MAX_DISTANCE)
    blades = int(values.aperture_blades)
    return Lens(radius=radius, focus=max(focus, MIN_FOCUS), blades=blades if blades >= 3 else 0,
                rotation=float(values.aperture_rotation), ratio=float(values.aperture_ratio))


def focus_point(dof, depsgraph, report: boundary.Report, owner: str) -> np.ndarray | None:
    """World position the focus goes through: the focus object's origin, or its bone's head with a
    focus_subtarget (as Cycles); None without a focus object (or with one whose matrix is not finite)."""
    target = dof.focus_object
    if target is None:
        return None
    target = target.original.evaluated_get(depsgraph) if depsgraph is not None else target
    matrix = np.array(target.matrix_world, dtype=np.float64)
    bone_name = getattr(dof, "focus_subtarget", "")
    pose = getattr(target, "pose", None)
    if bone_name and pose is not None and pose.bones.get(bone_name) is not None:
        matrix = matrix @ np.array(pose.bones[bone_name].matrix, dtype=np.float64)
    if not np.isfinite(matrix[:3, 3]).all():
        report.add(owner, "focus_object", target.name, "has a position that is not finite",
                   "focus_distance used", used=float(dof.focus_distance))
        return None
    return matrix[:3, 3]


def panorama_kind(data) -> str:
    """The panorama's type, for the message: the camera's `panorama_type` (4.2-5.0), else Cycles' own."""
    kind = getattr(data, "panorama_type", None)
    if kind is None:
        kind = getattr(getattr(data, "cycles", None), "panorama_type", None)
    return str(kind).lower().replace("_", " ") if kind else "panoramic"


def shifted(projection: np.ndarray, data, extra_shift: float) -> np.ndarray:
    """`projection` with the lens shift x grown by `extra_shift` (in units of the fitted frame side,
    as Camera.shift_x). The fitted side's share of the width comes from the projection's own x scale
    (p00 = 2 lens / sensor x fitted / width), so sensor fit and pixel aspect need no second derivation."""
    out = projection.copy()
    if data.type == "ORTHO":
        out[0, 3] -= out[0, 0] * extra_shift * data.ortho_scale
    else:
        sensor = data.sensor_height if data.sensor_fit == "VERTICAL" else data.sensor_width
        out[0, 2] += out[0, 0] * extra_shift * sensor / data.lens
    return out


def camera_values(camera_eval, render) -> Checked:
    """The camera's projection settings; raises UserError for one that cannot make an image."""
    data = camera_eval.data
    owner = f"camera '{camera_eval.name}'"
    kind = data.type if data.type in CAMERA_FIELDS else "PERSP"
    values = Checked(data, "camera", owner, None, fields=("type", *CAMERA_FIELDS[kind], *CAMERA_COMMON))
    if values.clip_end <= values.clip_start:
        raise UserError(f"{owner}: clip_end = {values.clip_end:g} is not beyond clip_start = "
                        f"{values.clip_start:g}: the camera cannot make an image")
    Checked(render, "camera_render", f"{owner} (scene render settings)", None)
    matrix = np.array(camera_eval.matrix_world, dtype=np.float64)
    if not np.isfinite(matrix).all() or abs(np.linalg.det(matrix[:3, :3])) < 1e-30:
        location = "(" + ", ".join(f"{v:g}" for v in matrix[:3, 3].tolist()) + ")"
        raise UserError(f"{owner}: matrix_world = {location} (location) with a "
                        f"{'non-finite' if not np.isfinite(matrix).all() else 'singular'} transform: the camera "
                        f"cannot make an image")
    return values


def check_view(view: np.ndarray, projection: np.ndarray, name: str) -> None:
    """The last check of a camera view (F12's or the viewport's): matrices finite and invertible."""
    for label, matrix in (("view matrix", view), ("projection", projection)):
        if not np.isfinite(matrix).all():
            raise UserError(f"{name}: its {label} is not finite: the camera cannot make an image")
        if abs(np.linalg.det(matrix)) < 1e-300:
            raise UserError(f"{name}: its {label} is singular: the camera cannot make an image")
