"""Blur: one fixed test image through every downscale x taps x linear-sampling combination.

Per combination the median GPU-synced ms of the blur passes and of the whole frame, RMSE and
PSNR against the exact float64 Gaussian of the full-resolution image (same sigma), and texture
fetches per pixel. In the same run: a plain copy pass at each size the chain writes (the
fill-rate floor, benchmarks/glsl/copy_frag.glsl) and Blender's compositor Blur node (Gaussian,
CPU) on the same image. The runner writes OUT/blur.md, OUT/blur.json and OUT/blur_accuracy.png.
"""

from __future__ import annotations

import itertools
import math
import statistics
import tempfile
import time
from pathlib import Path

import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.core import compat
from shaderdemo_addon.effects import blur as blur_effect
from shaderdemo_addon.render.renderer import get_renderer

from .common import REPO, default_mark, gpu_sync, markdown_table, top_camera
from .plot import PALETTE, scatter

NAME = "blur"
PLOT = "blur_accuracy.png"

DEFAULT = ("2", "9", False)  # the shipped default: 1/2 downscale, 9 whole-texel taps
PAIRED_ROUNDS = 7


def test_pattern(width: int, height: int) -> np.ndarray:
    """A fixed image with every frequency: gradient, checkerboard, rings, 1-px lines, noise, HDR dots."""
    y, x = np.mgrid[0:height, 0:width].astype(np.float64)
    image = np.zeros((height, width, 4))
    image[..., 0] = x / width
    image[..., 1] = ((x // 24 + y // 24) % 2) * 0.8 * (x < width / 2)
    r = np.hypot(x - width * 0.72, y - height * 0.5)
    image[..., 2] = 0.5 + 0.5 * np.cos(r / 6.0)
    image[(x.astype(int) % 97 == 0) | (y.astype(int) % 83 == 0), :3] = 1.0
    noise = np.random.default_rng(1).random((height, width))
    patch = (x > width * 0.1) & (x < width * 0.3) & (y > height * 0.6) & (y < height * 0.9)
    image[patch, 1] = noise[patch]
    image[..., 3] = 1.0
    return image


def test_scene(width: int, height: int):
    """An orthographic camera looking at one UNLIT quad textured with the pattern, filling the frame."""
    scene = bpy.data.scenes.new("accuracy_blur")
    scene.render.engine = "SHADERDEMO"
    scene.render.resolution_x, scene.render.resolution_y, scene.render.resolution_percentage = width, height, 100
    scene.view_settings.view_transform = "Standard"
    image = bpy.data.images.new("accuracy_pattern", width, height, float_buffer=True, alpha=True)
    image.pixels.foreach_set(test_pattern(width, height)[::-1].astype(np.float32).ravel())
    material = bpy.data.materials.new("accuracy_pattern")
    material.diffuse_color = (1.0, 1.0, 1.0, 1.0)
    if material.node_tree is None:
        material.use_nodes = True
    texture = material.node_tree.nodes.new("ShaderNodeTexImage")
    texture.image = image
    material.node_tree.links.new(texture.outputs["Color"], material.node_tree.nodes["Principled BSDF"].inputs[0])
    half = height / width
    mesh = bpy.data.meshes.new("accuracy_quad")
    mesh.from_pydata([(-1, -half, 0), (1, -half, 0), (1, half, 0), (-1, half, 0)], [], [(0, 1, 2, 3)])
    uv = mesh.uv_layers.new()
    uv.uv.foreach_set("vector", [0, 0, 1, 0, 1, 1, 0, 1])
    mesh.materials.append(material)
    quad = bpy.data.objects.new("accuracy_quad", mesh)
    quad.shaderdemo.shading_model = "UNLIT"
    scene.collection.objects.link(quad)
    top_camera(scene, "accuracy_camera", 2.0, 5.0)
    return scene


def median_frame(scene, frames: int, width: int, height: int):
    sd.render_image(scene, width, height)  # warm-up
    stats, image = [], None
    for _ in range(frames):
        image = sd.render_image(scene, width, height)
        stats.append(sd.last_frame_stats())
    blur_ms = statistics.median(sum(ms for name, ms in s["ms"].items() if name.startswith("blur_")) for s in stats)
    return image, blur_ms, statistics.median(s["total_ms"] for s in stats), stats[-1]


_copy_shader = None


def copy_shader():
    """benchmarks/glsl/copy_frag.glsl: a plain copy, the fill-rate floor (not part of the add-on)."""
    global _copy_shader
    if _copy_shader is None:
        from shaderdemo_addon.draw import shaders
        from shaderdemo_addon.core import glsl_source
        from shaderdemo_addon.draw.fullscreen import fullscreen_shader_info

        glsl_source.add_folder(REPO / "benchmarks" / "glsl")
        _copy_shader = shaders.compile_shader(fullscreen_shader_info("copy_frag.glsl", ("source",)))
    return _copy_shader


def copy_pass_ms(width: int, height: int, fmt: str, repeats: int) -> float:
    """Median ms of one full-screen copy into a width x height target: the fill-rate floor."""
    renderer = get_renderer()
    shader = copy_shader()
    source = gpu.types.GPUTexture((width, height), format=fmt)
    target = gpu.types.GPUTexture((width, height), format=fmt)
    framebuffer = gpu.types.GPUFrameBuffer(color_slots=(target,))
    batch = renderer.fullscreen_batch()
    times = []
    for _ in range(repeats + 1):
        start = time.perf_counter()
        with framebuffer.bind():
            gpu.state.viewport_set(0, 0, width, height)
            shader.bind()
            shader.uniform_sampler("source", source)
            batch.draw(shader)
        gpu_sync(target)
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times[1:])


def chain_floor_ms(width: int, height: int, factor: int, fmt: str, repeats: int) -> float:
    """Copy passes at the size of every pass the chain runs (downscale, H, V at 1/factor; composite)."""
    small = (max(1, round(width / factor)), max(1, round(height / factor)))
    passes = 3 if factor > 1 else 2
    return passes * copy_pass_ms(*small, fmt, repeats) + copy_pass_ms(width, height, fmt, repeats)


class CompositorBlur:
    """Blender's compositor Blur node (Gaussian, CPU) on the same image, in a scene of its own."""

    def __init__(self, sharp: np.ndarray, sigma: float) -> None:
        self.height, self.width = sharp.shape[:2]
        scene = self.scene = bpy.data.scenes.new("accuracy_compositor")
        scene.render.resolution_x, scene.render.resolution_y = self.width, self.height
        scene.render.resolution_percentage = 100
        scene.render.engine = "BLENDER_WORKBENCH"
        scene.render.compositor_device = "CPU"
        scene.render.use_compositing = True
        image = bpy.data.images.new("accuracy_sharp", self.width, self.height, float_buffer=True, alpha=True)
        image.pixels.foreach_set(np.ascontiguousarray(sharp[::-1], dtype=np.float32).ravel())
        tree, output, _restore = compat.compositor_tree(scene, "accuracy_blur")  # the scene is ours alone
        source = tree.nodes.new("CompositorNodeImage")
        source.image = image
        self.node = tree.nodes.new("CompositorNodeBlur")
        self.size = max(1, round(3.0 * sigma))  # Blender: Size s is a (2s + 1)-tap kernel with sigma ~ s / 3
        compat.set_gaussian_blur(self.node, self.size)
        tree.links.new(source.outputs[0], self.node.inputs[0])
        tree.links.new(self.node.outputs[0], output)
        self.render_ms()  # warm-up

    def render_ms(self) -> float:
        start = time.perf_counter()
        bpy.ops.render.render(scene=self.scene.name)
        return (time.perf_counter() - start) * 1000.0

    def image(self) -> np.ndarray:
        """The last render's result, (H, W, 4) float32, row 0 at the top."""
        with tempfile.TemporaryDirectory() as folder:
            path = str(Path(folder) / "compositor.exr")
            settings = self.scene.render.image_settings
            settings.file_format, settings.color_depth = "OPEN_EXR", "32"
            bpy.data.images["Render Result"].save_render(path, scene=self.scene)
            result = bpy.data.images.load(path)
            pixels = np.empty(self.width * self.height * 4, np.float32)
            result.pixels.foreach_get(pixels)
            bpy.data.images.remove(result)
        return pixels.reshape(self.height, self.width, 4)[::-1]

    def muted_ms(self, frames: int) -> float:
        """A render with the Blur node muted: what the compositor costs without blurring."""
        self.node.mute = True
        self.render_ms()
        ms = statistics.median(self.render_ms() for _ in range(frames))
        self.node.mute = False
        return ms


def paired_rounds(scene, compositor: CompositorBlur, width: int, height: int, fmt: str, rounds: int) -> list[dict]:
    """The default chain, the same chain with per-pixel taps (no quad sharing: what it buys), the
    compositor render and the chain's copy floor measured in turn, `rounds` times: a slow spell of
    this machine then slows all of them, so each round's ratios compare like with like (separate
    medians drifted by +-30 % between runs)."""
    factor = int(DEFAULT[0])
    result = []
    for _ in range(rounds):
        _image, blur_ms, _frame_ms, _stats = median_frame(scene, 3, width, height)
        blur_effect.quad_sharing_enabled = False
        try:
            _image, per_pixel_ms, _frame_ms, _stats = median_frame(scene, 3, width, height)
        finally:
            blur_effect.quad_sharing_enabled = True
        result.append({"blur_ms": blur_ms, "per_pixel_taps_ms": per_pixel_ms, "compositor_ms": compositor.render_ms(),
                       "floor_ms": chain_floor_ms(width, height, factor, fmt, 3)})
    return result


def error_metrics(image: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    rmse = float(np.sqrt(np.mean((image[..., :3].astype(np.float64) - reference) ** 2)))
    return rmse, (20.0 * math.log10(1.0 / rmse) if rmse > 0 else float("inf"))


def run(args, out: Path) -> dict:
    width, height = args.width, args.height
    scene = test_scene(width, height)
    props = scene.shaderdemo
    sharp = sd.render_image(scene, width, height)
    print(f"reference: exact float64 Gaussian, sigma {args.sigma} px, of the {width}x{height} test image", flush=True)
    reference = blur_effect.gaussian_blur_reference(sharp[..., :3], args.sigma)
    props.blur.enabled, props.blur.sigma = True, args.sigma
    rows = []
    grid = ((("2",), ("9",), (False,)) if args.quick else (("1", "2", "4"), ("5", "9", "13", "25"), (False, True)))
    for downscale, taps, linear in itertools.product(*grid):
        props.blur.downscale, props.blur.taps, props.blur.linear_sampling = downscale, taps, linear
        image, blur_ms, frame_ms, _stats = median_frame(scene, args.frames, width, height)
        rmse, psnr = error_metrics(image, reference)
        rows.append({"downscale": int(downscale), "taps": int(taps), "linear_sampling": linear, "blur_ms": blur_ms,
                     "frame_ms": frame_ms, "rmse": rmse, "psnr_db": psnr,
                     "fetches_per_pixel": blur_effect.fetches_per_pixel(int(taps), linear, int(downscale),
                                                                 quad_shared=bool(blur_effect.quad_sharing_verified)),
                     "default": (downscale, taps, linear) == DEFAULT})
        print(f"  1/{downscale} {taps:>2} taps {'linear' if linear else 'exact '}  {blur_ms:7.2f} ms  "
              f"RMSE {rmse:.5f}  PSNR {psnr:5.1f} dB", flush=True)
    floors = {f: chain_floor_ms(width, height, f, props.target_format, args.frames) for f in (1, 2, 4)}
    compositor = CompositorBlur(sharp, args.sigma)
    comp_rmse, comp_psnr = error_metrics(compositor.image(), reference)
    props.blur.downscale, props.blur.taps, props.blur.linear_sampling = DEFAULT
    rounds = paired_rounds(scene, compositor, width, height, props.target_format, 2 if args.quick else PAIRED_ROUNDS)
    comp_ms = statistics.median(r["compositor_ms"] for r in rounds)
    comp_base_ms = compositor.muted_ms(3)
    speedups = [r["compositor_ms"] / r["blur_ms"] for r in rounds]
    floor_ratios = [r["blur_ms"] / r["floor_ms"] for r in rounds]
    quad_gains = [r["per_pixel_taps_ms"] / r["blur_ms"] for r in rounds]
    default = next((r for r in rows if r["default"]), rows[0])
    summary = {
        "size": [width, height], "sigma": args.sigma, "gpu": gpu.platform.renderer_get(), "rows": rows,
        "quad_sharing": bool(blur_effect.quad_sharing_verified),
        "copy_floor_ms": floors,
        "compositor": {"size_input": compositor.size, "render_ms": comp_ms, "render_ms_node_muted": comp_base_ms,
                       "blur_node_ms": comp_ms - comp_base_ms, "rmse": comp_rmse, "psnr_db": comp_psnr},
        "paired_rounds": rounds,
        "default": {**default, "blur_ms_paired": statistics.median(r["blur_ms"] for r in rounds),
                    "speedup_vs_compositor": statistics.median(speedups),
                    "speedup_vs_compositor_range": [min(speedups), max(speedups)],
                    "speedup_vs_compositor_node_only": (comp_ms - comp_base_ms) / statistics.median(
                        r["blur_ms"] for r in rounds),
                    "per_pixel_taps_ms_paired": statistics.median(r["per_pixel_taps_ms"] for r in rounds),
                    "quad_sharing_speedup": statistics.median(quad_gains),
                    "quad_sharing_speedup_range": [min(quad_gains), max(quad_gains)],
                    "times_fill_rate_floor": statistics.median(floor_ratios),
                    "times_fill_rate_floor_range": [min(floor_ratios), max(floor_ratios)]},
    }
    return summary


def markdown(summary: dict) -> str:
    width, height = summary["size"]
    lines = [f"### Blur: {width}x{height}, sigma {summary['sigma']} px, {summary['gpu']}", ""]
    lines += markdown_table(
        ("downscale", "taps", "linear sampling", "blur ms", "frame ms", "RMSE", "PSNR dB", "fetches / px"),
        [(f"1/{r['downscale']}", r["taps"], f"{'yes' if r['linear_sampling'] else 'no'}{default_mark(r)}",
          f"{r['blur_ms']:.2f}", f"{r['frame_ms']:.1f}", f"{r['rmse']:.5f}", f"{r['psnr_db']:.1f}",
          f"{r['fetches_per_pixel']:.2f}") for r in summary["rows"]])
    comp, default, floors = summary["compositor"], summary["default"], summary["copy_floor_ms"]
    lines += ["", f"- Fill-rate floor (copy passes at the sizes the chain writes): full {floors[1]:.2f} ms, "
                  f"1/2 {floors[2]:.2f} ms, 1/4 {floors[4]:.2f} ms.",
              f"- Blender compositor, Blur node (Gaussian, CPU, Size {comp['size_input']}): "
              f"{comp['render_ms']:.1f} ms per render ({comp['render_ms_node_muted']:.1f} ms with the node muted, so "
              f"{comp['blur_node_ms']:.1f} ms for the blur); RMSE {comp['rmse']:.5f}, PSNR {comp['psnr_db']:.1f} dB.",
              f"- Default (1/{default['downscale']}, {default['taps']} taps, "
              f"{'linear sampling' if default['linear_sampling'] else 'whole-texel taps'}), measured in "
              f"{len(summary['paired_rounds'])} rounds that each time the chain, the chain with per-pixel taps, the "
              f"compositor render and the copy floor in turn: {default['blur_ms_paired']:.2f} ms; "
              f"{default['speedup_vs_compositor']:.1f}x "
              f"faster than the compositor render (rounds {default['speedup_vs_compositor_range'][0]:.1f}-"
              f"{default['speedup_vs_compositor_range'][1]:.1f}x; {default['speedup_vs_compositor_node_only']:.1f}x "
              f"than its blur alone), {default['times_fill_rate_floor']:.2f}x the fill-rate floor of its passes "
              f"(rounds {default['times_fill_rate_floor_range'][0]:.2f}-{default['times_fill_rate_floor_range'][1]:.2f}x).",
              f"- Quad sharing of whole-texel taps ({'on' if summary['quad_sharing'] else 'off: this GPU failed the check'}"
              f"): the same chain with per-pixel taps took {default['per_pixel_taps_ms_paired']:.2f} ms, "
              f"{default['quad_sharing_speedup']:.2f}x the time (rounds {default['quad_sharing_speedup_range'][0]:.2f}-"
              f"{default['quad_sharing_speedup_range'][1]:.2f}x).",
              ""]
    return "\n".join(lines)


def plot(summary: dict) -> np.ndarray:
    colors = {1: PALETTE[0], 2: PALETTE[1], 4: PALETTE[2]}
    points = [{"x": r["blur_ms"], "y": r["rmse"], "color": colors[r["downscale"]], "square": r["linear_sampling"],
               "label": f"{r['taps']}{'*' if r['default'] else ''}"} for r in summary["rows"]]
    comp = summary["compositor"]
    points.append({"x": comp["render_ms"], "y": comp["rmse"], "color": PALETTE[3], "label": "compositor"})
    legend = [("full resolution", colors[1], False), ("1/2 downscale", colors[2], False),
              ("1/4 downscale", colors[4], False), ("square: linear sampling", (0.3, 0.3, 0.3), True),
              ("Blender compositor Blur", PALETTE[3], False), ("label: taps, * default", (0.3, 0.3, 0.3), False)]
    width, height = summary["size"]
    return scatter(points, "milliseconds per frame (blur passes, GPU-synced)",
                   "RMSE vs exact float64 Gaussian", f"Blur: error against time ({width}x{height}, "
                   f"sigma {summary['sigma']} px, {summary['gpu'].split(' (')[0]})",
                   sd.image_io.text_mask, legend=legend)
