"""Light widgets as line batches (there is no geometry-shader stage): for each spot a line from
the light to its target with marks at its start, middle and end and the cone's rim at the range
distance; a star for each point light; an area light's outline and a line along its light; an arrow for
each sun. Drawn after shading and never
written to depth, so they take no part in lighting or shadows; parts hidden behind geometry are
drawn dimmed (a second draw with the depth test reversed), as an X-ray overlay.

GLSL: the wireframe shader (effects/wireframe/wire_vert.glsl, effects/wireframe/wire_frag.glsl).
"""

from __future__ import annotations

import gpu
import numpy as np

from ...draw.frame_data import pack_object_data, single_object_blocks
from ...draw.frame_graph import SCENE_DEPTH, FrameContext, RenderPass, framebuffer, set_pass_state
from .. import wireframe

RIM_SEGMENTS = 48
DEFAULT_SPOT_LENGTH = 2.0  # aim line length without a target or a custom distance
SUN_ARROW_LENGTH = 1.0
HIDDEN_DIMMING = 0.35  # brightness of widget parts behind geometry


def _basis(direction: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors perpendicular to `direction` and to each other."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(direction[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(direction, helper)
    u /= np.linalg.norm(u)
    return u, np.cross(direction, u)


def _cross_mark(centre, u, v, size) -> np.ndarray:
    return np.array([[centre - u * size, centre + u * size], [centre - v * size, centre + v * size]])


def spot_widget(light) -> np.ndarray:
    """(n, 2, 3) segments: aim line, three marks, cone rim and four cone edges."""
    start = np.asarray(light.position, dtype=np.float64)
    axis = np.asarray(light.axis, dtype=np.float64)
    if light.target is not None and np.linalg.norm(light.target - start) > 1e-6:
        end = np.asarray(light.target, dtype=np.float64)
    else:
        end = start + axis * (light.range if light.range > 0 else DEFAULT_SPOT_LENGTH)
    length = float(np.linalg.norm(end - start))
    line_dir = (end - start) / length if length > 1e-9 else axis
    u, v = _basis(line_dir)
    mark = max(0.04 * length, 0.02)
    segments = [np.array([[start, end]])]
    for centre in (start, (start + end) / 2, end):
        segments.append(_cross_mark(centre, u, v, mark))
    if light.kind == "SPOT":
        rim_distance = light.range if light.range > 0 else max(length, 1e-3)
        half = min(light.spot_size / 2.0, np.pi / 2)
        au, av = _basis(axis)
        angles = np.linspace(0.0, 2 * np.pi, RIM_SEGMENTS + 1)
        centre = start + axis * rim_distance * np.cos(half)
        radius = rim_distance * np.sin(half)
        rim = centre + radius * (np.cos(angles)[:, None] * au + np.sin(angles)[:, None] * av)
        segments.append(np.stack([rim[:-1], rim[1:]], axis=1))
        edges = rim[:-1:RIM_SEGMENTS // 4]
        segments.append(np.stack([np.broadcast_to(start, edges.shape), edges], axis=1))
    return np.concatenate(segments)


def point_widget(light) -> np.ndarray:
    centre = np.asarray(light.position, dtype=np.float64)
    return np.array([[centre - e * 0.2, centre + e * 0.2] for e in np.eye(3)])


def area_widget(light) -> np.ndarray:
    """An area light's outline (its corners, or the ellipse through 48 points) and a line along its light
    from the centre, as long as its larger half-axis."""
    centre = np.asarray(light.position, dtype=np.float64)
    angles = np.linspace(0.0, 2 * np.pi, (RIM_SEGMENTS if light.ellipse else 4) + 1)
    if not light.ellipse:
        angles = angles + np.pi / 4  # the corners, at (+-1, +-1) along the half-axes
    scale = 1.0 if light.ellipse else np.sqrt(2.0)
    rim = centre + scale * (np.cos(angles)[:, None] * light.half_x + np.sin(angles)[:, None] * light.half_y)
    reach = max(float(np.linalg.norm(light.half_x)), float(np.linalg.norm(light.half_y)))
    normal = np.array([[centre, centre + np.asarray(light.axis, dtype=np.float64) * reach]])
    return np.concatenate([np.stack([rim[:-1], rim[1:]], axis=1), normal])


def sun_widget(sun) -> np.ndarray:
    """An arrow from the sun's position along the direction its light travels."""
    start = np.asarray(sun.position, dtype=np.float64)
    travel = -np.asarray(sun.direction_to_light, dtype=np.float64)
    tip = start + travel * SUN_ARROW_LENGTH
    u, v = _basis(travel)
    back = tip - travel * 0.25 * SUN_ARROW_LENGTH
    return np.array([[start, tip], [tip, back + u * 0.1], [tip, back - u * 0.1], [tip, back + v * 0.1],
                     [tip, back - v * 0.1]])


def widget_color(rgb) -> tuple:
    rgb = np.asarray(rgb, dtype=np.float64)  # finite: the boundary checked the light's values
    peak = rgb.max()
    return tuple((rgb / peak) if peak > 1e-12 else np.ones(3))


def widget_lines(snapshot) -> list[tuple[tuple, np.ndarray]]:
    """(colour, segments) for every light of the snapshot."""
    lines = [(widget_color(s.color), sun_widget(s)) for s in snapshot.suns]
    for light in snapshot.local_lights:
        shape = {"SPOT": spot_widget, "AREA": area_widget}.get(light.kind, point_widget)(light)
        lines.append((widget_color(light.color), shape))
    return lines


def passes(snapshot, plan, graph) -> list[RenderPass]:
    """Widgets draw over the frame's colour as it is by now (after the blur: unblurred)."""
    settings = snapshot.values
    shown = settings.widgets.in_render if settings.purpose == "RENDER" else settings.widgets.enabled
    if not shown or not (snapshot.suns or snapshot.local_lights):
        return []
    output = graph.color_input()
    frame_batches = {}  # built by the frame's first run: a frame of several samples draws them per sample
    return [RenderPass("light_widgets", lambda ctx: draw_widgets(ctx, output, frame_batches), writes=(output,),
                       reads=(SCENE_DEPTH,))]


def widget_batches(snapshot) -> list:
    """A (colour, LINES batch) per light, in world space."""
    batches = []
    for color, segments in widget_lines(snapshot):
        points = np.ascontiguousarray(segments.reshape(-1, 3), dtype=np.float32)
        fmt = gpu.types.GPUVertFormat()
        fmt.attr_add(id="pos", comp_type="F32", len=3, fetch_mode="FLOAT")
        vbo = gpu.types.GPUVertBuf(fmt, len(points))
        vbo.attr_fill("pos", points)
        batches.append((np.array(color), gpu.types.GPUBatch(type="LINES", buf=vbo)))
    return batches


def draw_widgets(ctx: FrameContext, output: str, frame_batches: dict | None = None) -> None:
    shader = ctx.shaders.get(wireframe.SHADER_NAME)
    frame_batches = {} if frame_batches is None else frame_batches
    if "batches" not in frame_batches:
        frame_batches["batches"] = widget_batches(ctx.snapshot)
    batches = frame_batches["batches"]
    # world space: the model is the identity, object -> clip is this sample's camera
    in_world = single_object_blocks(pack_object_data(np.eye(4), np.eye(4), view_projection=ctx.resources.view_projection))
    fb = framebuffer(ctx, (output,), SCENE_DEPTH)
    with fb.bind():
        for depth_test, dimming in (("GREATER", HIDDEN_DIMMING), ("LESS_EQUAL", 1.0)):
            set_pass_state(fb, ctx.width, ctx.height, depth_test=depth_test, depth_write=False)
            shader.bind()
            shader.uniform_block("frame", ctx.resources.frame_ubo)
            in_world.bind(shader, 0)
            shader.uniform_float("depth_bias", wireframe.DEPTH_BIAS)
            for color, batch in batches:
                shader.uniform_float("wire_color", (*(color * dimming), 1.0))
                batch.draw(shader)
                ctx.count_draw(0)
