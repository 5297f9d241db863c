"""Tessellation: an icosphere of subdivision 1 through every factor and surface mode.

Per setting: triangles, CPU ms to subdivide, upload ms, frame ms and the distance of vertices
and triangle centroids from the true sphere; then throughput against Subdivision Surface
(Simple, Catmull-Clark) and bmesh.ops.subdivide_edges. The runner writes OUT/tessellation.md,
OUT/tessellation.json and OUT/tessellation_accuracy.png.
"""

from __future__ import annotations

import math
import statistics
from pathlib import Path

import bpy
import gpu
import numpy as np

import shaderdemo_addon as sd
from shaderdemo_addon.blender.render_api import evaluated_depsgraph

from .common import icosphere, markdown_table, timed_median
from .plot import PALETTE, scatter

NAME = "tessellation"
PLOT = "tessellation_accuracy.png"

def sphere_errors(positions: np.ndarray, triangles: np.ndarray) -> dict:
    """Distances from the unit sphere of the vertices and of the triangle centroids."""
    vertex = np.abs(np.linalg.norm(positions, axis=1) - 1.0)
    centroid = np.abs(np.linalg.norm(positions[triangles].mean(axis=1), axis=1) - 1.0)
    return {"vertex_max": float(vertex.max()), "vertex_mean": float(vertex.mean()),
            "centroid_max": float(centroid.max()), "centroid_mean": float(centroid.mean())}


def run(args, out: Path) -> dict:
    from shaderdemo_addon.draw.mesh_buffers import upload_mesh
    from shaderdemo_addon.scene import mesh_cache, tessellation
    from shaderdemo_addon.scene.mesh_read import extract_mesh

    repeats = max(3, args.frames)
    mesh = icosphere(1)
    arrays = extract_mesh(mesh)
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
            upload_ms = timed_median(lambda: upload_mesh(result), repeats)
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
    return summary


def tessellation_throughput(repeats: int, subdivisions: int = 4) -> list[dict]:
    """Output triangles per second at comparable counts: ours, Subdivision Surface (Simple and
    Catmull-Clark, through the depsgraph) and bmesh.ops.subdivide_edges, on an icosphere of
    subdivision 4 (bmesh's: 1280 triangles). Ours includes normals and UVs; so does the modifier's mesh."""
    import bmesh

    from shaderdemo_addon.scene import mesh_cache
    from shaderdemo_addon.scene.mesh_read import extract_mesh

    mesh = icosphere(subdivisions)
    arrays = extract_mesh(mesh)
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
            depsgraph = evaluated_depsgraph(scene)

            def evaluate():
                ob.update_tag(refresh={"DATA"})
                graph = evaluated_depsgraph(scene)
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


def markdown(summary: dict) -> str:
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


def plot(summary: dict) -> np.ndarray:
    colors = {"FLAT": PALETTE[0], "PHONG": PALETTE[1], "PN": PALETTE[2]}
    points = [{"x": max(r["cpu_ms"], 1e-3), "y": max(r["centroid_max"], 1e-6), "color": colors[r["surface"]],
               "label": str(r["factor"])} for r in summary["rows"]]
    legend = [(name.title() if name != "PN" else "PN triangles", color, False) for name, color in colors.items()]
    legend.append(("label: factor", (0.3, 0.3, 0.3), False))
    return scatter(points, "CPU milliseconds to tessellate (median)", "max centroid distance from the sphere",
                   f"Tessellation: error against time ({summary['input']})", sd.image_io.text_mask, legend=legend)

