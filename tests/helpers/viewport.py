"""A headless 3D viewport in Rendered shading: the real engine's view_update and view_draw,
drawn into a GPUOffScreen through a region and 3D-view data built from a camera."""

from __future__ import annotations

from types import SimpleNamespace

import gpu
import numpy as np
from mathutils import Matrix

from shaderdemo_addon.blender.engine import ShaderDemoRenderEngine
from shaderdemo_addon.blender.render_api import evaluated_depsgraph


class EngineStandIn:
    """What view_draw asks of the RenderEngine instance Blender would pass: the display
    transform (none here: the image stays linear, as render_image's) and report()."""

    def __init__(self) -> None:
        self.reports: list[tuple[set, str]] = []
        self.redraws_asked = 0  # tag_redraw() calls: the viewport accumulating samples asks for more

    def bind_display_space_shader(self, _scene) -> None:
        pass

    def unbind_display_space_shader(self) -> None:
        pass

    def report(self, kind, message) -> None:
        self.reports.append((kind, message))

    def tag_redraw(self) -> None:
        self.redraws_asked += 1


class Viewport:
    """One viewport looking through `camera` (default: the scene camera); `perspective` is its
    RegionView3D.view_perspective ('CAMERA': the camera view, which shows the camera's depth of field)."""

    def __init__(self, scene, width: int, height: int, camera=None, perspective: str = "PERSP") -> None:
        self.scene, self.width, self.height, self.camera = scene, width, height, camera
        self.perspective = perspective
        self.engine = EngineStandIn()
        self.offscreen = gpu.types.GPUOffScreen(width, height, format="RGBA32F")

    def draw(self) -> np.ndarray:
        """One redraw (view_update, then view_draw) as an (H, W, 4) image, row 0 at the top."""
        depsgraph = evaluated_depsgraph(self.scene)
        camera = (self.camera or self.scene.camera).evaluated_get(depsgraph)
        context = SimpleNamespace(
            scene=self.scene, region=SimpleNamespace(width=self.width, height=self.height),
            region_data=SimpleNamespace(view_matrix=camera.matrix_world.inverted(),
                                        window_matrix=camera.calc_matrix_camera(depsgraph, x=self.width,
                                                                                y=self.height),
                                        view_perspective=self.perspective))
        buffer = gpu.types.Buffer("FLOAT", self.width * self.height * 4)
        with self.offscreen.bind():
            fb = gpu.state.active_framebuffer_get()
            fb.clear(color=(0.0, 0.0, 0.0, 0.0))
            with gpu.matrix.push_pop(), gpu.matrix.push_pop_projection():
                # Pixel space, as Blender sets it up for a region before an engine's view_draw.
                gpu.matrix.load_identity()
                gpu.matrix.load_projection_matrix(Matrix.Identity(4))
                gpu.matrix.translate((-1.0, -1.0))
                gpu.matrix.scale((2.0 / self.width, 2.0 / self.height))
                ShaderDemoRenderEngine.view_update(self.engine, context, depsgraph)
                ShaderDemoRenderEngine.view_draw(self.engine, context, depsgraph)
            fb.read_color(0, 0, self.width, self.height, 4, 0, "FLOAT", data=buffer)
        return np.frombuffer(buffer, dtype=np.float32).reshape(self.height, self.width, 4)[::-1].copy()

    def free(self) -> None:
        self.offscreen.free()
