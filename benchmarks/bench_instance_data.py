"""Where one instanced draw reads each instance's data on llvmpipe: uniform buffers of chunks of blocks
(one draw_instanced per chunk, the instance's block at object_base + gl_InstanceID) against an RGBA32F
texture (one texel row per instance, texelFetch in both stages, one draw_instanced for all), and one draw
per instance (the fallback) beside them. 10 000 instances of an 80- and of a 320-triangle icosphere
(bench_instances.py's, and one subdivision more) on a 100 x 100 grid, a 104-float block per instance (the size of our ObjectData), the blocks made again every frame (as
every sample makes them), each frame timed to a one-texel read-back; configurations interleaved round
by round, median and spread of the rounds' medians. GLSL: benchmarks/glsl/instance_data_*.glsl.

    .venv/bin/python benchmarks/bench_instance_data.py [--rounds 5] [--frames 5] [--size 480]
"""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import checkouts  # benchmarks/ is the script's folder

SIDE = 100
VEC4S = 26  # 104 floats: frame_data.py's ObjectData with the registry's effects
CONFIGS = ("UBO chunks of 39 (16 KiB)", "UBO chunks of 157 (64 KiB)", "texture, one draw", "one draw per instance")


def shader(chunk: int | None):
    """The benchmark's shader: chunk None reads the texture, else uniform chunks of `chunk` blocks."""
    import gpu

    from shaderdemo_addon.core.glsl_source import load_glsl
    from shaderdemo_addon.draw.shaders import compile_shader

    interface = gpu.types.GPUStageInterfaceInfo(f"instance_data_{chunk}")
    interface.smooth("VEC3", "v_normal")
    interface.smooth("VEC3", "v_world")
    interface.flat("INT", "v_instance")
    info = gpu.types.GPUShaderCreateInfo()
    if chunk is None:
        info.define("FROM_TEXTURE")
        info.sampler(0, "FLOAT_2D", "instance_data")
    else:
        info.typedef_source(f"struct Block {{ vec4 v[{VEC4S}]; }};\nstruct Chunk {{ Block blocks[{chunk}]; }};\n")
        info.uniform_buf(1, "Chunk", "chunk")
    info.push_constant("INT", "object_base")
    info.vertex_in(0, "VEC3", "pos")
    info.vertex_in(1, "VEC3", "nor")
    info.vertex_out(interface)
    info.fragment_out(0, "VEC4", "out_color")
    info.vertex_source(load_glsl("instance_data_vert.glsl"))
    info.fragment_source(load_glsl("instance_data_frag.glsl"))
    return compile_shader(info)


def icosphere_batch(sh, subdivisions: int):
    import bmesh
    import bpy
    import numpy as np
    from gpu_extras.batch import batch_for_shader

    mesh = bpy.data.meshes.new("BenchIco")
    bm = bmesh.new()
    bmesh.ops.create_icosphere(bm, subdivisions=subdivisions, radius=0.4)
    bm.to_mesh(mesh)
    bm.free()
    mesh.calc_loop_triangles()
    positions = np.empty(len(mesh.vertices) * 3, np.float32)
    mesh.vertices.foreach_get("co", positions)
    triangles = np.empty(len(mesh.loop_triangles) * 3, np.int32)
    mesh.loop_triangles.foreach_get("vertices", triangles)
    positions = positions.reshape(-1, 3)
    normals = positions / np.linalg.norm(positions, axis=1, keepdims=True)
    bpy.data.meshes.remove(mesh)
    return batch_for_shader(sh, "TRIS", {"pos": positions, "nor": normals}, indices=triangles.reshape(-1, 3)), \
        len(triangles) // 3


def blocks(view_projection):
    """(SIDE * SIDE, VEC4S * 4) float32: every instance's block, column-major matrices as frame_data.py."""
    import numpy as np

    count = SIDE * SIDE
    models = np.tile(np.eye(4), (count, 1, 1))
    xs, ys = np.meshgrid(np.arange(SIDE) - SIDE / 2, np.arange(SIDE) - SIDE / 2)
    models[:, 0, 3], models[:, 1, 3] = xs.ravel(), ys.ravel()
    data = np.zeros((count, VEC4S * 4), np.float32)
    data[:, 0:16] = models.transpose(0, 2, 1).reshape(count, 16)
    data[:, 16:32] = models.transpose(0, 2, 1).reshape(count, 16)
    data[:, 32:48] = np.matmul(view_projection, models).transpose(0, 2, 1).reshape(count, 16)
    data[:, 52:56] = [0.8, 0.6, 0.3, 1.0]
    return data


def frame_ms(gpu, fb, sh, batch, data, config: str, width: int, height: int) -> float:
    import numpy as np

    start = time.perf_counter()
    with fb.bind():
        gpu.state.viewport_set(0, 0, width, height)
        gpu.state.depth_test_set("LESS")
        gpu.state.depth_mask_set(True)
        fb.clear(color=(0.0, 0.0, 0.0, 1.0), depth=1.0)
        sh.bind()
        keep = []
        if config.startswith("texture"):
            texture = gpu.types.GPUTexture((VEC4S, len(data)), format="RGBA32F",
                                           data=gpu.types.Buffer("FLOAT", data.size, data.ravel()))
            keep.append(texture)
            sh.uniform_sampler("instance_data", texture)
            sh.uniform_int("object_base", 0)
            batch.draw_instanced(sh, instance_start=0, instance_count=len(data))
        else:
            chunk = 39 if "39" in config else 157
            count = -(-len(data) // chunk)
            padded = np.zeros((count * chunk, data.shape[1]), np.float32)
            padded[:len(data)] = data
            for k, part in enumerate(padded.reshape(count, -1)):
                raw = part.tobytes()
                ubo = gpu.types.GPUUniformBuf(gpu.types.Buffer("UBYTE", len(raw), raw))
                keep.append(ubo)
                sh.uniform_block("chunk", ubo)
                n = min(chunk, len(data) - k * chunk)
                if config.startswith("one draw"):
                    for slot in range(n):
                        sh.uniform_int("object_base", slot)
                        batch.draw(sh)
                else:
                    sh.uniform_int("object_base", 0)
                    batch.draw_instanced(sh, instance_start=0, instance_count=n)
        fb.read_color(0, 0, 1, 1, 4, 0, "FLOAT")
    gpu.state.depth_test_set("NONE")
    gpu.state.depth_mask_set(False)
    return (time.perf_counter() - start) * 1000.0


def main(argv: list[str]) -> int:
    args = checkouts.arguments(__doc__, ["--rounds", "5", "--frames", "5", "--size", "480", *argv])
    sys.path.insert(0, str(checkouts.REPO))
    import bpy
    import gpu
    import numpy as np

    import shaderdemo_addon as sd
    from shaderdemo_addon.core import glsl_source

    glsl_source.add_folder(Path(__file__).resolve().parent / "glsl")
    sd.register()
    sd.blender.gpu_context.ensure()
    width, height = args.size, args.size * 9 // 16
    projection = np.diag([2.0 / 104.0, 2.0 / (104.0 * height / width), -0.01, 1.0])
    data = blocks(projection)
    shaders = {config: shader(None if config.startswith("texture") else (39 if "39" in config else 157))
               for config in CONFIGS}
    color = gpu.types.GPUTexture((width, height), format="RGBA16F")
    depth = gpu.types.GPUTexture((width, height), format="DEPTH_COMPONENT32F")
    fb = gpu.types.GPUFrameBuffer(color_slots=(color,), depth_slot=depth)
    print(f"Blender {bpy.app.version_string}, load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    tables = {}
    for subdivisions in (2, 3):
        batch, triangles = icosphere_batch(shaders[CONFIGS[0]], subdivisions)
        images, medians = {}, {config: [] for config in CONFIGS}
        for round_index in range(args.rounds + 1):  # round 0: the warm-up
            for config in CONFIGS:
                times = [frame_ms(gpu, fb, shaders[config], batch, data, config, width, height)
                         for _ in range(args.frames)]
                if round_index:
                    medians[config].append(statistics.median(times))
                if config not in images:
                    buffer = gpu.types.Buffer("FLOAT", width * height * 4)
                    with fb.bind():
                        fb.read_color(0, 0, width, height, 4, 0, "FLOAT", data=buffer)
                    images[config] = np.frombuffer(buffer, np.float32).copy()
        reference = images[CONFIGS[-1]]
        print(f"\n{SIDE * SIDE} instances x {triangles} triangles, {width}x{height}")
        print("| instance data | frame ms: median of rounds | spread | draws | max difference from one draw per instance |")
        print("|---|---|---|---|---|")
        table = tables[triangles] = {}
        for config in CONFIGS:
            chunk = None if config.startswith("texture") else (39 if "39" in config else 157)
            draws = 1 if chunk is None else (SIDE * SIDE if config.startswith("one draw") else -(-SIDE * SIDE // chunk))
            values = medians[config]
            difference = float(np.abs(images[config] - reference).max())
            table[config] = {"ms": statistics.median(values), "spread": [min(values), max(values)], "draws": draws,
                             "max_difference": difference}
            print(f"| {config} | {statistics.median(values):.0f} | {min(values):.0f}-{max(values):.0f} | {draws} | "
                  f"{difference:.2g} |")
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    checkouts.write_json(args, "bench_instance_data.json", {"tables": tables, "load": os.getloadavg(),
                                                           "rounds": args.rounds, "frames": args.frames})
    del shaders, batch, fb, color, depth
    sd.unregister()
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
