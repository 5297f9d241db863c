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


def camera_view_from_object(depsgraph, camera_eval, width: int, height: int) -> CameraView:
    render = depsgraph.scene_eval.render
    boundary.camera_values(camera_eval, render)  # UserError for a camera that cannot make an image
    projection = camera_eval.calc_matrix_camera(
        depsgraph, x=width, y=height, scale_x=render.pixel_aspect_x, scale_y=render.pixel_aspect_y
    )
    world = np.array(camera_eval.matrix_world, dtype=np.float64)
    view = CameraView(
        view=np.linalg.inv(world), projection=np.array(projection, dtype=np.float64),
        position=world[:3, 3].copy(), width=width, height=height,
    )
    boundary.check_view(view.view, view.projection, f"camera '{camera_eval.name}'")
    return view
