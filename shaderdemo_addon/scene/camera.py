"""The frame's camera as plain data: view and projection matrices, checked at the boundary."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import boundary


@dataclass(frozen=True)
class CameraView:
    view: np.ndarray  # 4x4 world -> view
    projection: np.ndarray  # 4x4 view -> clip
    position: np.ndarray  # world-space eye position
    width: int
    height: int
    name: str = ""  # the camera object's (its depth of field is named in the warnings); '' for a viewport's view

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
    boundary.camera_values(camera_eval, render)  # UserError for a camera that cannot make an image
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
    view = CameraView(
        view=np.linalg.inv(world), projection=projection,
        position=world[:3, 3].copy(), width=width, height=height, name=camera_eval.name,
    )
    boundary.check_view(view.view, view.projection, f"camera '{camera_eval.name}'")
    return view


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
