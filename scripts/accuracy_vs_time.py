"""What accuracy costs in time: every quality setting as a point of error against milliseconds.

    .venv/bin/python scripts/accuracy_vs_time.py [--out report] [--size 1920x1080] [--sigma 3] [--frames 7]

Tessellation section: an icosphere of subdivision 1 through every factor and surface mode
(triangles, CPU ms to subdivide, upload ms, frame ms, distance from the true sphere), and
throughput against Subdivision Surface (Simple, Catmull-Clark) and bmesh.ops.subdivide_edges.

Shadow section: every map resolution x filter x bias setting on a floor with a resting cube:
ms per frame, the share of floor pixels misclassified against BVH ray casts towards the
sun, acne (false shadow on a floor lit at 80 degrees) and peter-panning (lit gap at the
cube's foot, in pixels).

Cascade section: the teapot on floors of 8, 50 and 200 units under a sun, for every cascade count x
map resolution (and the fit before cascades): IoU of the shadowed floor against BVH ray casts, ms
per frame, the depth pass and each cascade's share; then the shimmer of a camera moved by quarter
texels (scripts/shadow_truth.py).

Blur section: one fixed test image through every downscale x taps x linear-sampling
combination; per combination the median GPU-synced ms of the blur passes and of the whole
frame, RMSE and PSNR against the exact float64 Gaussian of the full-resolution image (same
sigma), and texture fetches per pixel. In the same run: a plain copy pass at each size the
chain writes (the fill-rate floor) and Blender's compositor Blur node (Gaussian, CPU) on the
same image. Writes OUT/blur.md, OUT/blur.json and OUT/blur_accuracy.png; prints the table.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import statistics
import sys
import tempfile
import time
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "scripts"))

import bpy  # noqa: E402
import gpu  # noqa: E402
import numpy as np  # noqa: E402

import plot  # noqa: E402
import shaderdemo_addon as sd  # noqa: E402
from shaderdemo_addon.blender import compat  # noqa: E402
from shaderdemo_addon.effects import blur  # noqa: E402
from shaderdemo_addon.render.frame_graph import _sync  # noqa: E402
from shaderdemo_addon.render.renderer import get_renderer  # noqa: E402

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
    scene = bpy.data.scenes.new("accuracy_vs_time")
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


def top_camera(scene, name: str, ortho_scale: float, height: float):
    """The scene's camera: orthographic, `height` above the origin, looking straight down."""
    data = bpy.data.cameras.new(name)
    data.type, data.ortho_scale = "ORTHO", ortho_scale
    camera = bpy.data.objects.new(name, data)
    camera.location = (0.0, 0.0, height)
    scene.collection.objects.link(camera)
    scene.camera = camera
    return camera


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
        from shaderdemo_addon.render import shaders
        from shaderdemo_addon.render.fullscreen import fullscreen_shader_info

        shaders.add_folder(REPO / "benchmarks" / "glsl")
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
        _sync(target)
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
        blur.quad_sharing_enabled = False
        try:
            _image, per_pixel_ms, _frame_ms, _stats = median_frame(scene, 3, width, height)
        finally:
            blur.quad_sharing_enabled = True
        result.append({"blur_ms": blur_ms, "per_pixel_taps_ms": per_pixel_ms, "compositor_ms": compositor.render_ms(),
                       "floor_ms": chain_floor_ms(width, height, factor, fmt, 3)})
    return result


def error_metrics(image: np.ndarray, reference: np.ndarray) -> tuple[float, float]:
    rmse = float(np.sqrt(np.mean((image[..., :3].astype(np.float64) - reference) ** 2)))
    return rmse, (20.0 * math.log10(1.0 / rmse) if rmse > 0 else float("inf"))


def blur_section(args, out: Path) -> dict:
    width, height = args.width, args.height
    scene = test_scene(width, height)
    props = scene.shaderdemo
    sharp = sd.render_image(scene, width, height)
    print(f"reference: exact float64 Gaussian, sigma {args.sigma} px, of the {width}x{height} test image", flush=True)
    reference = blur.gaussian_blur_reference(sharp[..., :3], args.sigma)
    props.blur.enabled, props.blur.sigma = True, args.sigma
    rows = []
    grid = ((("2",), ("9",), (False,)) if args.quick else (("1", "2", "4"), ("5", "9", "13", "25"), (False, True)))
    for downscale, taps, linear in itertools.product(*grid):
        props.blur.downscale, props.blur.taps, props.blur.linear_sampling = downscale, taps, linear
        image, blur_ms, frame_ms, _stats = median_frame(scene, args.frames, width, height)
        rmse, psnr = error_metrics(image, reference)
        rows.append({"downscale": int(downscale), "taps": int(taps), "linear_sampling": linear, "blur_ms": blur_ms,
                     "frame_ms": frame_ms, "rmse": rmse, "psnr_db": psnr,
                     "fetches_per_pixel": blur.fetches_per_pixel(int(taps), linear, int(downscale),
                                                                 quad_shared=bool(blur.quad_sharing_verified)),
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
        "quad_sharing": bool(blur.quad_sharing_verified),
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
    write_section(out, "blur", summary, blur_markdown(summary), lambda: write_plot(summary, out / "blur_accuracy.png", scene))
    return summary


def blur_markdown(summary: dict) -> str:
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


def write_plot(summary: dict, path: Path, scene) -> None:
    colors = {1: plot.PALETTE[0], 2: plot.PALETTE[1], 4: plot.PALETTE[2]}
    points = [{"x": r["blur_ms"], "y": r["rmse"], "color": colors[r["downscale"]], "square": r["linear_sampling"],
               "label": f"{r['taps']}{'*' if r['default'] else ''}"} for r in summary["rows"]]
    comp = summary["compositor"]
    points.append({"x": comp["render_ms"], "y": comp["rmse"], "color": plot.PALETTE[3], "label": "compositor"})
    legend = [("full resolution", colors[1], False), ("1/2 downscale", colors[2], False),
              ("1/4 downscale", colors[4], False), ("square: linear sampling", (0.3, 0.3, 0.3), True),
              ("Blender compositor Blur", plot.PALETTE[3], False), ("label: taps, * default", (0.3, 0.3, 0.3), False)]
    width, height = summary["size"]
    canvas = plot.scatter(points, "milliseconds per frame (blur passes, GPU-synced)",
                          "RMSE vs exact float64 Gaussian", f"Blur: error against time ({width}x{height}, "
                          f"sigma {summary['sigma']} px, {summary['gpu'].split(' (')[0]})",
                          sd.image_io.text_mask, legend=legend)
    save_plot(canvas, path, scene)


# ---------------------------------------------------------------------------------------------
# Tessellation


def icosphere(subdivisions: int):
    import bmesh

    mesh = bpy.data.meshes.new(f"accuracy_ico_{subdivisions}")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=1.0, calc_uvs=True)
    bm.to_mesh(mesh)
    bm.free()
    mesh.shade_smooth()
    return mesh


def timed_median(function, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append((time.perf_counter() - start) * 1000.0)
    return statistics.median(times)


def sphere_errors(positions: np.ndarray, triangles: np.ndarray) -> dict:
    """Distances from the unit sphere of the vertices and of the triangle centroids."""
    vertex = np.abs(np.linalg.norm(positions, axis=1) - 1.0)
    centroid = np.abs(np.linalg.norm(positions[triangles].mean(axis=1), axis=1) - 1.0)
    return {"vertex_max": float(vertex.max()), "vertex_mean": float(vertex.mean()),
            "centroid_max": float(centroid.max()), "centroid_mean": float(centroid.mean())}


def tessellation_section(args, out: Path) -> dict:
    from shaderdemo_addon.scene import mesh_cache, tessellation

    repeats = max(3, args.frames)
    mesh = icosphere(1)
    arrays = mesh_cache.extract_mesh(mesh)
    scene = bpy.data.scenes.new("accuracy_tessellation")
    scene.render.engine = "SHADERDEMO"
    ob = bpy.data.objects.new("accuracy_ico", mesh)
    scene.collection.objects.link(ob)
    camera = bpy.data.objects.new("accuracy_tess_camera", bpy.data.cameras.new("accuracy_tess_camera"))
    camera.location = (0.0, -4.0, 0.0)
    camera.rotation_euler = (math.pi / 2, 0.0, 0.0)
    scene.collection.objects.link(camera)
    scene.camera = camera
    rows = []
    for surface in tessellation.SURFACES:
        for factor in ((1, 4) if args.quick else (1, 2, 4, 8, 16, 32)):
            settings = (float(factor), float(factor), "INTEGER", surface)
            cpu_ms = timed_median(lambda: mesh_cache.tessellated_arrays(arrays, settings), repeats)
            result = mesh_cache.tessellated_arrays(arrays, settings)
            upload_ms = timed_median(lambda: mesh_cache.upload_mesh(result), repeats)
            ob.shaderdemo.tessellation.enabled = True
            ob.shaderdemo.tessellation.edge_factor = ob.shaderdemo.tessellation.inside_factor = float(factor)
            ob.shaderdemo.tessellation.surface = surface
            sd.render_image(scene, 512, 512)
            frame_ms = statistics.median(
                (sd.render_image(scene, 512, 512), sd.last_frame_stats()["total_ms"])[1] for _ in range(repeats))
            triangles = result.triangle_count
            tris = np.concatenate(list(result.triangles_by_material.values()))
            rows.append({"surface": surface, "factor": factor, "triangles": triangles, "cpu_ms": cpu_ms,
                         "upload_ms": upload_ms, "frame_ms": frame_ms,
                         **sphere_errors(result.corner_positions.astype(np.float64), tris)})
            print(f"  {surface:5} factor {factor:2}: {triangles:>7,} triangles  {cpu_ms:7.2f} ms  "
                  f"centroid error {rows[-1]['centroid_max']:.5f}", flush=True)
    throughput = tessellation_throughput(repeats, 2 if args.quick else 4)
    summary = {"input": "icosphere, subdivision 1 (20 triangles)", "rows": rows, "throughput": throughput,
               "gpu": gpu.platform.renderer_get()}
    write_section(out, "tessellation", summary, tessellation_markdown(summary), lambda: write_tessellation_plot(summary, out / "tessellation_accuracy.png", scene))
    return summary


def tessellation_throughput(repeats: int, subdivisions: int = 4) -> list[dict]:
    """Output triangles per second at comparable counts: ours, Subdivision Surface (Simple and
    Catmull-Clark, through the depsgraph) and bmesh.ops.subdivide_edges, on an icosphere of
    subdivision 4 (bmesh's: 1280 triangles). Ours includes normals and UVs; so does the modifier's mesh."""
    import bmesh

    from shaderdemo_addon.scene import mesh_cache

    mesh = icosphere(subdivisions)
    arrays = mesh_cache.extract_mesh(mesh)
    results = []
    for factor in (4, 8):
        settings = (float(factor), float(factor), "INTEGER", "FLAT")
        ms = timed_median(lambda: mesh_cache.tessellated_arrays(arrays, settings), repeats)
        triangles = len(arrays.triangles_by_material[0]) * factor * factor
        results.append({"method": f"Shader Demo, factor {factor}, flat", "triangles": triangles, "ms": ms})
    scene = bpy.data.scenes.new("accuracy_subsurf")
    ob = bpy.data.objects.new("accuracy_subsurf", mesh)
    scene.collection.objects.link(ob)
    modifier = ob.modifiers.new("Subdivision", "SUBSURF")
    for subdivision_type in ("SIMPLE", "CATMULL_CLARK"):
        modifier.subdivision_type = subdivision_type
        for level in (2, 3):
            modifier.levels = level
            modifier.use_limit_surface = False
            depsgraph = sd.blender.render_api.evaluated_depsgraph(scene)

            def evaluate():
                ob.update_tag(refresh={"DATA"})
                graph = sd.blender.render_api.evaluated_depsgraph(scene)
                evaluated = ob.evaluated_get(graph).data
                evaluated.calc_loop_triangles()
                return len(evaluated.loop_triangles)

            triangles = evaluate()
            ms = timed_median(evaluate, repeats)
            results.append({"method": f"Subdivision Surface {subdivision_type.title()}, level {level}",
                            "triangles": triangles, "ms": ms})
            del depsgraph
    for cuts in (3, 7):
        def subdivide():
            bm = bmesh.new()
            bm.from_mesh(mesh)
            bmesh.ops.subdivide_edges(bm, edges=bm.edges[:], cuts=cuts, use_grid_fill=True)
            bmesh.ops.triangulate(bm, faces=bm.faces[:])
            count = len(bm.faces)
            bm.free()
            return count

        triangles = subdivide()
        results.append({"method": f"bmesh.ops.subdivide_edges, {cuts} cuts", "triangles": triangles,
                        "ms": timed_median(subdivide, repeats)})
    for r in results:
        r["triangles_per_second"] = r["triangles"] / (r["ms"] / 1000.0)
    return results


def tessellation_markdown(summary: dict) -> str:
    lines = [f"### Tessellation: {summary['input']}, {summary['gpu']}", ""]
    lines += markdown_table(
        ("surface", "factor", "triangles", "CPU ms", "upload ms", "frame ms (512²)", "vertex err max",
         "vertex err mean", "centroid err max", "centroid err mean"),
        [(r["surface"], r["factor"], f"{r['triangles']:,}", f"{r['cpu_ms']:.2f}", f"{r['upload_ms']:.2f}",
          f"{r['frame_ms']:.1f}", f"{r['vertex_max']:.5f}", f"{r['vertex_mean']:.5f}", f"{r['centroid_max']:.5f}",
          f"{r['centroid_mean']:.5f}") for r in summary["rows"]])
    lines += ["", "Throughput on an icosphere of subdivision 4 (1280 triangles):", ""]
    lines += markdown_table(
        ("method", "output triangles", "ms", "triangles / s"),
        [(r["method"], f"{r['triangles']:,}", f"{r['ms']:.1f}", f"{r['triangles_per_second'] / 1e6:.2f} M")
         for r in summary["throughput"]])
    ours = max(r["triangles_per_second"] for r in summary["throughput"] if r["method"].startswith("Shader Demo"))
    simple = max(r["triangles_per_second"] for r in summary["throughput"] if "Simple" in r["method"])
    lines += ["", f"Ours vs Subdivision Surface (Simple): {ours / simple:.1f}x the triangles per second.", ""]
    return "\n".join(lines)


def write_tessellation_plot(summary: dict, path: Path, scene) -> None:
    colors = {"FLAT": plot.PALETTE[0], "PHONG": plot.PALETTE[1], "PN": plot.PALETTE[2]}
    points = [{"x": max(r["cpu_ms"], 1e-3), "y": max(r["centroid_max"], 1e-6), "color": colors[r["surface"]],
               "label": str(r["factor"])} for r in summary["rows"]]
    legend = [(name.title() if name != "PN" else "PN triangles", color, False) for name, color in colors.items()]
    legend.append(("label: factor", (0.3, 0.3, 0.3), False))
    canvas = plot.scatter(points, "CPU milliseconds to tessellate (median)", "max centroid distance from the sphere",
                          f"Tessellation: error against time ({summary['input']})", sd.image_io.text_mask,
                          legend=legend)
    save_plot(canvas, path, scene)


# ---------------------------------------------------------------------------------------------
# Shadows


def shadow_scene(size: int, zenith_degrees: float, with_cube: bool):
    """Floor (white, 12 x 12) seen from above by an orthographic camera; a unit cube resting on it."""
    import bmesh

    scene = bpy.data.scenes.new(f"accuracy_shadow_{zenith_degrees}_{with_cube}")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"  # the 0.2 ambient the thresholds below assume
    mesh = bpy.data.meshes.new("accuracy_floor")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=6.0)
    bm.to_mesh(mesh)
    bm.free()
    scene.collection.objects.link(bpy.data.objects.new("accuracy_floor", mesh))
    box = None
    if with_cube:
        cube_mesh = bpy.data.meshes.new("accuracy_cube")
        bm = bmesh.new()
        bmesh.ops.create_cube(bm, size=1.0)
        bm.to_mesh(cube_mesh)
        bm.free()
        box = bpy.data.objects.new("accuracy_cube", cube_mesh)
        box.location = (0.0, 0.0, 0.5)
        scene.collection.objects.link(box)
    top_camera(scene, "accuracy_shadow_camera", 8.0, 20.0)
    light = bpy.data.lights.new("accuracy_sun", "SUN")
    light.energy, light.use_shadow = 0.8, True
    sun_ob = bpy.data.objects.new("accuracy_sun", light)
    angle = math.radians(zenith_degrees)
    from mathutils import Vector

    sun_ob.rotation_euler = Vector((math.sin(angle) * 0.8, math.sin(angle) * 0.6, math.cos(angle))).to_track_quat(
        "Z", "Y").to_euler()
    scene.collection.objects.link(sun_ob)
    return scene, box, sun_ob


def ray_cast_truth(scene, box, sun_ob, size: int, scale: float):
    """(shadowed, floor) masks from BVH ray casts: floor pixels whose ray towards the sun hits the cube."""
    from mathutils import Vector
    from mathutils.bvhtree import BVHTree

    depsgraph = sd.blender.render_api.evaluated_depsgraph(scene)  # evaluated transforms of this (inactive) scene
    box, sun_ob = box.evaluated_get(depsgraph), sun_ob.evaluated_get(depsgraph)
    world = box.matrix_world
    tree = BVHTree.FromPolygons([world @ v.co for v in box.data.vertices], [p.vertices[:] for p in box.data.polygons])
    to_light = (sun_ob.matrix_world.to_3x3() @ Vector((0.0, 0.0, 1.0))).normalized()
    centres = (np.arange(size) + 0.5) / size * scale - scale / 2
    shadowed = np.zeros((size, size), bool)
    floor = np.zeros((size, size), bool)
    down = Vector((0.0, 0.0, -1.0))
    for row in range(size):
        y = -centres[row]
        for col in range(size):
            x = centres[col]
            if tree.ray_cast(Vector((x, y, 10.0)), down)[0] is not None:
                continue
            floor[row, col] = True
            shadowed[row, col] = tree.ray_cast(Vector((x, y, 1e-4)), to_light)[0] is not None
    return shadowed, floor


BIAS_SETTINGS = {"none": (0.0, 0.0, 0.0), "default": (1.0, 1.5, 1.0), "high": (4.0, 6.0, 4.0)}


def shadow_section(args, out: Path) -> dict:
    size, scale, repeats = (48 if args.quick else 256), 8.0, max(3, args.frames // 2)
    scene, box, sun_ob = shadow_scene(size, 45.0, True)
    print("shadows: ray-casting the truth ...", flush=True)
    truth, floor = ray_cast_truth(scene, box, sun_ob, size, scale)
    sun_ob.data.use_shadow = False
    unshadowed = sd.render_image(scene, size, size)
    sun_ob.data.use_shadow = True
    acne_scene, _, acne_sun = shadow_scene(size, 80.0, False)
    acne_sun.data.use_shadow = False
    acne_plain = sd.render_image(acne_scene, size, size)
    acne_sun.data.use_shadow = True
    footprint = ~floor
    near_cube = np.zeros_like(footprint)
    for shift in range(1, 4):
        for axis in (0, 1):
            near_cube |= np.roll(footprint, shift, axis) | np.roll(footprint, -shift, axis)
    near_cube &= floor & truth
    rows = []
    resolutions = ("512", "2048") if args.quick else ("512", "1024", "2048", "4096")
    filters = ("PCF3",) if args.quick else ("NONE", "PCF3", "PCF5", "POISSON")
    for resolution in resolutions:
        for filter_mode in filters:
            for bias_name, bias in BIAS_SETTINGS.items():
                for target in (scene, acne_scene):
                    props = target.shaderdemo
                    props.shadows.resolution, props.shadows.filter = resolution, filter_mode
                    props.shadows.bias_constant, props.shadows.bias_slope, props.shadows.normal_offset = bias
                sd.render_image(scene, size, size)  # renders the map
                times = []
                for _ in range(repeats):  # the map is re-used: the cost of shading with it
                    image = sd.render_image(scene, size, size)
                    times.append(sd.last_frame_stats()["total_ms"])
                get_renderer().shadow_cache.clear()  # force the depth pass once more: its cost
                sd.render_image(scene, size, size)
                depth_ms = sum(ms for name, ms in sd.last_frame_stats()["ms"].items() if name.startswith("shadow_"))
                measured = (unshadowed[..., 0] - image[..., 0] > 0.05) & floor
                acne_image = sd.render_image(acne_scene, size, size)
                rows.append({
                    "resolution": int(resolution), "filter": filter_mode, "bias": bias_name,
                    "frame_ms": statistics.median(times), "depth_pass_ms": depth_ms,
                    "misclassified": float((measured != truth)[floor].mean()),
                    "iou": float((measured & truth).sum() / max((measured | truth).sum(), 1)),
                    "acne_pixels": int((acne_plain[..., 0] - acne_image[..., 0] > 0.05).sum()),
                    "peter_panning_pixels": float((near_cube & ~measured).sum() / max(near_cube.sum(), 1) * 3.0),
                })
                r = rows[-1]
                print(f"  {resolution:>4} {filter_mode:7} bias {bias_name:7}: {r['frame_ms']:6.1f} ms  "
                      f"misclassified {r['misclassified']:.4f}  acne {r['acne_pixels']:5}  "
                      f"peter-panning {r['peter_panning_pixels']:.2f} px", flush=True)
    summary = {"size": [size, size], "gpu": gpu.platform.renderer_get(), "rows": rows,
               "scene": "12 x 12 floor, unit cube resting on it, sun 45 degrees from the zenith (acne: 80 degrees, "
                        "floor only), orthographic camera from above"}
    write_section(out, "shadows", summary, shadow_markdown(summary), lambda: write_shadow_plot(summary, out / "shadows_accuracy.png", scene))
    return summary


def shadow_markdown(summary: dict) -> str:
    lines = [f"### Shadows: {summary['scene']}; {summary['size'][0]}x{summary['size'][1]}, {summary['gpu']}", ""]
    lines += markdown_table(
        ("map", "filter", "bias", "frame ms", "depth pass ms", "misclassified", "IoU", "acne px (80°)",
         "peter-panning px"),
        [(r["resolution"], r["filter"], r["bias"], f"{r['frame_ms']:.1f}", f"{r['depth_pass_ms']:.1f}",
          f"{r['misclassified']:.4f}", f"{r['iou']:.3f}", r["acne_pixels"], f"{r['peter_panning_pixels']:.2f}")
         for r in summary["rows"]])
    return "\n".join(lines) + "\n"


def write_shadow_plot(summary: dict, path: Path, scene) -> None:
    colors = {"NONE": plot.PALETTE[0], "PCF3": plot.PALETTE[1], "PCF5": plot.PALETTE[2], "POISSON": plot.PALETTE[3]}
    points = [{"x": r["frame_ms"], "y": max(r["misclassified"], 1e-5), "color": colors[r["filter"]],
               "square": r["bias"] != "default", "label": str(r["resolution"]) + ("*" if r["bias"] == "default"
                                                                                  and r["filter"] == "PCF3"
                                                                                  and r["resolution"] == 2048 else "")}
              for r in summary["rows"] if r["bias"] != "none"]
    legend = [(name, color, False) for name, color in colors.items()]
    legend += [("square: high bias", (0.3, 0.3, 0.3), True), ("label: map size, * default", (0.3, 0.3, 0.3), False)]
    canvas = plot.scatter(points, "milliseconds per frame (map re-used)", "share of misclassified floor pixels",
                          "Shadows: error against time (default and high bias)", sd.image_io.text_mask, legend=legend)
    save_plot(canvas, path, scene)


# ---------------------------------------------------------------------------------------------
# Sun cascades: what camera-fitted cascaded maps buy on floors of growing size


def cascade_section(args, out: Path) -> dict:
    """The teapot on floors of 8, 50 and 200 units (scripts/shadow_truth.py): for every cascade count x
    map resolution, and the previous fit (one map over every receiver), the IoU of the shadowed floor
    against BVH ray casts, the frame time with the maps re-used, the depth pass's time and each
    cascade's share of it; then the shimmer of a camera moved by quarter texels."""
    import shadow_truth
    from shaderdemo_addon.effects.shadows import cascades as cascade_fit
    from shaderdemo_addon.effects import shadows

    width, height = (128, 96) if args.quick else (256, 192)
    repeats = 1 if args.quick else max(3, args.frames // 2)
    floors = (200.0,) if args.quick else (8.0, 50.0, 200.0)
    counts = (4,) if args.quick else (1, 2, 3, 4)
    resolutions = ("1024",) if args.quick else ("512", "1024", "2048", "4096")
    rows = []
    for floor_size in floors:
        scene = bpy.data.scenes.new(f"accuracy_cascades_{floor_size:g}")
        scene.render.engine = "SHADERDEMO"
        scene.shaderdemo.light_units = "ORIGINAL"  # sun 0.8 + ambient 0.2: the visibility is read off the floor
        teapot, sun, _camera = shadow_truth.teapot_scene(scene, floor_size, sd)
        fits = [("receivers", 1)] + [("view", count) for count in counts]
        for fit, count in fits:
            for resolution in resolutions:
                shadows.SUN_FIT = "RECEIVERS" if fit == "receivers" else "VIEW"
                scene.shaderdemo.shadows.cascade_count, scene.shaderdemo.shadows.resolution = count, resolution
                try:
                    accuracy = shadow_truth.shadow_iou(scene, teapot, sun, floor_size, width, height, sd)
                    sd.render_image(scene, width, height)  # the maps for this camera
                    frames = []
                    for _ in range(repeats):
                        sd.render_image(scene, width, height)
                        frames.append(sd.last_frame_stats())
                    get_renderer().shadow_cache.clear()  # the depth pass once more: its cost and its cascades'
                    sd.render_image(scene, width, height)
                    depth = sd.last_frame_stats()
                finally:
                    shadows.SUN_FIT = "VIEW"
                sun_map = depth["shadow_maps"][0]
                row = {"floor": floor_size, "fit": fit, "cascades": count, "resolution": int(resolution),
                       **accuracy, "frame_ms": statistics.median(f["total_ms"] for f in frames),
                       "lit_ms": statistics.median(f["ms"]["lit_objects"] for f in frames),
                       "depth_pass_ms": depth["ms"][f"shadow_depth:{sun.name}"],
                       "cascade_ms": [c["ms"] for c in sun_map["cascades"]],
                       "texel_world": [c["texel_world"] for c in sun_map["cascades"]] or [None],
                       "tile": sun_map["resolution"], "map_bytes": sun_map["size"][0] * sun_map["size"][1] * 4}
                rows.append(row)
                print(f"  floor {floor_size:5g} {fit:9} x{count} {resolution:>4}: IoU {row['iou']:.3f}  "
                      f"false {row['false_shadow']:4}  missed {row['missed_shadow']:4}  frame {row['frame_ms']:6.1f} ms  "
                      f"depth {row['depth_pass_ms']:6.1f} ms", flush=True)
        bpy.data.batch_remove(list(scene.objects))
        bpy.data.scenes.remove(scene)
    shimmer_rows = []
    scene = bpy.data.scenes.new("accuracy_cascades_shimmer")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"
    teapot, sun, _camera = shadow_truth.teapot_scene(scene, 200.0, sd)
    settings = [("defaults", 4, "2048", True), ("coarse: 1 cascade, 512", 1, "512", True),
                ("coarse, not snapped", 1, "512", False)][:1 if args.quick else 3]
    for label, count, resolution, snap in settings:
        scene.shaderdemo.shadows.cascade_count, scene.shaderdemo.shadows.resolution = count, resolution
        cascade_fit.SNAP = snap
        try:
            result = shadow_truth.shimmer(scene, teapot, sun, 200.0, 128, 96, sd,
                                          steps=(1,) if args.quick else (1, 2, 3, 4))
        finally:
            cascade_fit.SNAP = True
        for step in result["steps"]:
            shimmer_rows.append({"setting": label, "texel_world": result["texel_world"], **step})
            print(f"  shimmer {label:24} {step['quarter_texels']}/4 texel: max {step['max_displacement_px']:.0f} px, "
                  f"{step['beyond_one_pixel']} pixels beyond 1 px", flush=True)
    bpy.data.batch_remove(list(scene.objects))
    bpy.data.scenes.remove(scene)
    summary = {"size": [width, height], "gpu": gpu.platform.renderer_get(), "rows": rows, "shimmer": shimmer_rows,
               "scene": "the Utah teapot (height 1.2) on a white floor, sun 53 degrees from the zenith, perspective "
                        "camera 5 units away (clip end 100), defaults otherwise (PCF 3x3, biases 1 / 1.5 / 1)"}
    write_section(out, "cascades", summary, cascade_markdown(summary),
                  lambda: write_cascade_plot(summary, out / "cascades_accuracy.png", bpy.data.scenes[0]))
    return summary


def cascade_markdown(summary: dict) -> str:
    lines = [f"### Sun cascades: {summary['scene']}; {summary['size'][0]}x{summary['size'][1]}, {summary['gpu']}", "",
             "IoU of the shadowed floor (visibility < 0.5) against BVH ray casts; *receivers* is the fit before "
             "cascades (one map over every receiver). *map* is the Shadow Map setting, the side of the sun's map; "
             "2-4 cascades share it in tiles of half its side. Frame ms with the maps re-used; the depth pass "
             "re-renders every cascade, each timed on its own (the first one's time includes clearing the map).",
             ""]
    lines += markdown_table(
        ("floor", "fit", "cascades", "map", "tile", "IoU", "false shadow px", "missed px", "frame ms", "lit pass ms",
         "depth pass ms", "ms per cascade", "texel (cascade 0)"),
        [(f"{r['floor']:g}", r["fit"], r["cascades"], r["resolution"], r["tile"], f"{r['iou']:.3f}", r["false_shadow"],
          r["missed_shadow"], f"{r['frame_ms']:.1f}", f"{r['lit_ms']:.1f}", f"{r['depth_pass_ms']:.1f}",
          " / ".join(f"{ms:.1f}" for ms in r["cascade_ms"] if ms is not None) or "-",
          f"{r['texel_world'][0]:.4f}" if r["texel_world"][0] else "-") for r in summary["rows"]])
    lines += ["", "Shimmer: the camera moved sideways by quarter texels of cascade 0 (floor 200); the largest "
                  "distance, in pixels, by which a shadow edge moved where the ray-cast truth did not change.", ""]
    lines += markdown_table(
        ("setting", "texel", "moved (texels)", "changed px", "changed in truth", "max edge move px", "px beyond 1"),
        [(r["setting"], f"{r['texel_world']:.4f}", f"{r['quarter_texels']}/4", r["changed_pixels"],
          r["changed_in_truth"], f"{r['max_displacement_px']:.0f}", r["beyond_one_pixel"]) for r in summary["shimmer"]])
    return "\n".join(lines) + "\n"


def write_cascade_plot(summary: dict, path: Path, scene) -> None:
    colors = {"receivers": plot.PALETTE[0], 1: plot.PALETTE[1], 2: plot.PALETTE[2], 3: plot.PALETTE[3],
              4: plot.PALETTE[4 % len(plot.PALETTE)]}
    points = [{"x": r["frame_ms"] + r["depth_pass_ms"], "y": max(1.0 - r["iou"], 1e-4),
               "color": colors["receivers" if r["fit"] == "receivers" else r["cascades"]],
               "square": r["floor"] >= 200, "label": f"{r['floor']:g}:{r['resolution']}"} for r in summary["rows"]]
    legend = [("one map over all receivers", colors["receivers"], False)]
    legend += [(f"{n} cascade{'s' if n > 1 else ''}", colors[n], False) for n in (1, 2, 3, 4)]
    legend += [("square: floor 200", (0.3, 0.3, 0.3), True), ("label: floor:map", (0.3, 0.3, 0.3), False)]
    canvas = plot.scatter(points, "ms per frame with the depth pass", "1 - IoU against ray casts",
                          "Sun shadows: error against time", sd.image_io.text_mask, legend=legend)
    save_plot(canvas, path, scene)


# ---------------------------------------------------------------------------------------------
# Lighting precision and the index page


def lighting_section(args, out: Path) -> dict:
    """float16 and float32 colour targets against the float64 reference of the lighting equation, on
    a sphere under an orthographic camera (every pixel's normal known analytically)."""
    from shaderdemo_addon.effects.lit import shade_reference
    from shaderdemo_addon.scene.snapshot import SunLight

    size = 96 if args.quick else 512
    scene = bpy.data.scenes.new("accuracy_lighting")
    scene.render.engine = "SHADERDEMO"
    scene.shaderdemo.light_units = "ORIGINAL"  # the reference below: colour x strength suns, 0.2 ambient
    scene.shaderdemo.use_background_override = True
    mesh = icosphere(6)
    ball = bpy.data.objects.new("accuracy_ball", mesh)
    scene.collection.objects.link(ball)
    top_camera(scene, "accuracy_light_camera", 2.4, 10.0)
    suns = []
    for index, (color, direction, strength) in enumerate((((1.0, 0.3, 0.2), (1.0, 0.4, 0.8), 0.9),
                                                          ((0.2, 0.5, 1.0), (-0.7, 0.3, 0.6), 0.7))):
        light = bpy.data.lights.new(f"accuracy_sun_{index}", "SUN")
        light.color, light.energy, light.use_shadow = color, strength, False
        ob = bpy.data.objects.new(f"accuracy_sun_{index}", light)
        d = np.array(direction) / np.linalg.norm(direction)
        from mathutils import Vector

        ob.rotation_euler = Vector(d).to_track_quat("Z", "Y").to_euler()
        scene.collection.objects.link(ob)
        suns.append(SunLight(ob.name, d, np.array(color) * strength))
    centres = (np.arange(size) + 0.5) / size * 2.4 - 1.2
    x, y = np.meshgrid(centres, -centres)
    r2 = x * x + y * y
    normals = np.stack([x, y, np.sqrt(np.clip(1 - r2, 0, None))], axis=-1)
    reference = shade_reference(normals, np.array([0.8, 0.8, 0.8]), suns, [0.2] * 3)
    inside = r2 < 0.9**2
    rows = []
    for fmt in ("RGBA16F", "RGBA32F"):
        scene.shaderdemo.target_format = fmt
        sd.render_image(scene, size, size)
        times = [(sd.render_image(scene, size, size), sd.last_frame_stats()["total_ms"]) for _ in range(3)]
        image = times[-1][0]
        error = np.abs(image[..., :3].astype(np.float64) - reference)[inside]
        rows.append({"format": fmt, "frame_ms": statistics.median(t[1] for t in times), "max_error": float(error.max()),
                     "mean_error": float(error.mean()), "default": fmt == "RGBA32F"})
        print(f"  lighting {fmt}: max error {error.max():.2e}, mean {error.mean():.2e}", flush=True)
    summary = {"size": size, "rows": rows, "gpu": gpu.platform.renderer_get()}
    lines = [f"### Lighting precision: {size}x{size} sphere (icosphere of subdivision 6) under two suns, "
             "against the float64 reference", ""]
    lines += markdown_table(("target", "frame ms", "max error", "mean error"),
                            [(f"{r['format']}{default_mark(r)}", f"{r['frame_ms']:.1f}", f"{r['max_error']:.2e}",
                              f"{r['mean_error']:.2e}") for r in rows])
    lines.append("\nThe remaining error of RGBA32F is the faceted sphere's interpolated normals; RGBA16F adds "
                 "its 11-bit mantissa (about 5e-4 near 1).\n")
    write_section(out, "lighting", summary, "\n".join(lines))
    return summary


def machine_description() -> str:
    import os
    import platform

    cpu = platform.processor() or "unknown CPU"
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as info:
            cpu = next((line.split(":", 1)[1].strip() for line in info if line.startswith("model name")), cpu)
    except OSError:
        pass
    return (f"{gpu.platform.renderer_get()} ({gpu.platform.version_get()}), {cpu}, {os.cpu_count()} cores, "
            f"Blender {bpy.app.version_string}")


def write_index(out: Path, sections: list[str], args) -> None:
    """report/index.md: the machine, then every section's table, with links to the plots."""
    names = {"lighting": "lighting.md", "blur": "blur.md", "tessellation": "tessellation.md", "shadows": "shadows.md",
             "cascades": "cascades.md"}
    plots = {"blur": "blur_accuracy.png", "tessellation": "tessellation_accuracy.png", "shadows": "shadows_accuracy.png",
             "cascades": "cascades_accuracy.png"}
    lines = ["# What accuracy costs in time", "",
             f"Measured on: {machine_description()}{' (quick configuration)' if args.quick else ''}.",
             "The numbers are for this machine; run `scripts/accuracy_vs_time.py` on yours.", ""]
    for section in sections:
        lines.append((out / names[section]).read_text())
        if section in plots:
            lines += [f"![{section}]({plots[section]})", ""]
    (out / "index.md").write_text("\n".join(lines))


def markdown_table(header, rows) -> list[str]:
    """A Markdown table's lines: the header, its rule, one line per row of cells."""
    return [f"| {' | '.join(header)} |", "|" + "---|" * len(header)] + [
        f"| {' | '.join(str(cell) for cell in row)} |" for row in rows]


def default_mark(row: dict) -> str:
    return " **(default)**" if row["default"] else ""


def write_section(out: Path, stem: str, summary: dict, markdown: str, plot_section=None) -> None:
    """OUT/<stem>.json and OUT/<stem>.md, the section's plot if it has one, and the table on stdout."""
    (out / f"{stem}.json").write_text(json.dumps(summary, indent=2))
    (out / f"{stem}.md").write_text(markdown)
    if plot_section is not None:
        plot_section()
    print(markdown)


def save_plot(canvas: np.ndarray, path: Path, scene) -> None:
    """A display-referred plot saved through the Standard view transform, so its colours are kept."""
    rgba = np.concatenate([plot.display_to_linear(canvas), np.ones(canvas.shape[:2] + (1,))], axis=-1)
    previous = scene.view_settings.view_transform, scene.view_settings.look
    scene.view_settings.view_transform, scene.view_settings.look = "Standard", "None"
    try:
        sd.image_io.save_png(rgba, path, scene)
    finally:
        scene.view_settings.view_transform, scene.view_settings.look = previous


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=str(REPO / "report"))
    parser.add_argument("--size", default="1920x1080")
    parser.add_argument("--sigma", type=float, default=3.0)
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--sections", default="lighting,blur,tessellation,shadows,cascades",
                        help="comma-separated: lighting, blur, tessellation, shadows, cascades")
    parser.add_argument("--quick", action="store_true", help="a small configuration (CI): few settings, small images")
    args = parser.parse_args(argv)
    args.width, args.height = (int(v) for v in args.size.lower().split("x"))
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    sd.register()
    sd.blender.gpu_context.ensure()
    sections = {"lighting": lighting_section, "blur": blur_section, "tessellation": tessellation_section,
                "shadows": shadow_section, "cascades": cascade_section}
    done = []
    for name in args.sections.split(","):
        sections[name.strip()](args, out)
        done.append(name.strip())
    write_index(out, done, args)
    print(f"wrote the report to {out} (index.md)")
    sd.unregister()
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv[1:]))
    except Exception as error:
        print(f"accuracy_vs_time: error: {error}", file=sys.stderr)
        raise
