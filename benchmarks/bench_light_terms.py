"""What the light-property terms and light linking cost a frame: the surface pass's GPU-synced
milliseconds on one scene, plain, with every light's Temperature, Exposure and factors set, and
with light linking (each light's receivers half of the objects, blockers a third), this checkout
against another's (the "before"), in interleaved rounds of separate processes.

    .venv/bin/python benchmarks/bench_light_terms.py [--before DIR] [--rounds 3] [--frames 7] [--size 512]

The scene: 16 UV spheres (2k triangles each) on a floor, 3 suns (one shadowed), a shadowed spot and 4
point lights, Blender units, 1 sample. Each process renders every variant `--frames` times after a
warm-up and keeps the median and the fastest of `lit_objects` (the frame graph's pass time, read-back
synced: the fastest is the least disturbed by other load on a shared machine) and the median frame; `--before DIR` runs DIR's add-on in the other processes (e.g. a checkout of main),
alternating with this one. Prints a table; writes DIR/bench_light_terms.json.
"""

from __future__ import annotations

import math
import statistics
import sys

import checkouts  # benchmarks/ is the script's folder

VARIANTS = ("plain", "properties", "linked")


def build_scene(bpy, size: int):
    """The scene (also benchmarks/bench_principled.py's): (scene, the 16 spheres and the floor, the lights)."""
    import bmesh

    scene = checkouts.camera_scene(bpy, "bench_light_terms", size, (0.0, -9.0, 7.0), (math.radians(52), 0.0, 0.0))
    objects = []
    for index in range(17):
        mesh = bpy.data.meshes.new(f"M{index}")
        bm = bmesh.new()
        if index == 16:
            bmesh.ops.create_grid(bm, x_segments=1, y_segments=1, size=6.0)
        else:
            bmesh.ops.create_uvsphere(bm, u_segments=32, v_segments=32, radius=0.5)
        bm.to_mesh(mesh)
        bm.free()
        ob = bpy.data.objects.new(f"O{index}", mesh)
        if index < 16:
            ob.location = (-3.0 + 2.0 * (index % 4), -3.0 + 2.0 * (index // 4), 0.5)
        scene.collection.objects.link(ob)
        objects.append(ob)
    lights = []
    for index, (kind, location, energy, shadow) in enumerate(
            [("SUN", (1, -1, 5), 2.0, True), ("SUN", (-2, 1, 5), 1.0, False), ("SUN", (0, 3, 5), 0.5, False),
             ("SPOT", (0, -4, 6), 800.0, True), ("POINT", (-3, -3, 2), 100.0, False),
             ("POINT", (3, -3, 2), 100.0, False), ("POINT", (-3, 3, 2), 100.0, False),
             ("POINT", (3, 3, 2), 100.0, False)]):
        data = bpy.data.lights.new(f"L{index}", kind)
        data.energy, data.use_shadow = energy, shadow
        if kind == "SPOT":
            data.spot_size = math.radians(80)
        ob = bpy.data.objects.new(f"L{index}", data)
        ob.location = location
        ob.rotation_euler = (math.radians(20), 0.0, 0.0)
        scene.collection.objects.link(ob)
        lights.append(ob)

    return scene, objects, lights


def run_one(repo: str, frames: int, size: int) -> dict:
    """In this process: the variants' median milliseconds with `repo`'s add-on."""
    sys.path.insert(0, repo)
    import bpy

    import shaderdemo_addon as sd

    sd.register()
    sd.blender.gpu_context.ensure()
    scene, objects, lights = build_scene(bpy, size)

    def frame_ms():
        sd.render_image(scene)
        stats = sd.last_frame_stats()
        return stats["ms"].get("lit_objects", float("nan")), stats.get("total_ms", float("nan"))

    result = {}
    for variant in VARIANTS:
        if variant == "properties":
            for ob in lights:
                data = ob.data
                data.diffuse_factor, data.specular_factor = 0.8, 0.5
                if hasattr(data, "use_temperature"):
                    data.use_temperature, data.temperature, data.exposure = True, 3500.0, 0.5
        if variant == "linked" and hasattr(lights[0], "light_linking"):
            for index, ob in enumerate(lights):
                receivers = bpy.data.collections.new(f"R{index}")
                blockers = bpy.data.collections.new(f"B{index}")
                for k, target in enumerate(objects):
                    if (k + index) % 2 == 0 or target is objects[-1]:
                        receivers.objects.link(target)
                    if (k + index) % 3 == 0:
                        blockers.objects.link(target)
                ob.light_linking.receiver_collection, ob.light_linking.blocker_collection = receivers, blockers
        frame_ms()  # warm-up: compiles, uploads, shadow maps
        samples = [frame_ms() for _ in range(frames)]
        result[variant] = {"lit_ms": statistics.median(s[0] for s in samples),
                           "frame_ms": statistics.median(s[1] for s in samples),
                           "lit_min_ms": min(s[0] for s in samples)}  # the least disturbed by other load
    sd.unregister()
    return result


def main(argv: list[str]) -> int:
    args = checkouts.arguments(__doc__, argv)
    if checkouts.print_child_result(run_one, args):
        return 0
    runs = checkouts.collect(__file__, args)
    print("\n| checkout | variant | lit_objects ms: median | fastest | frame ms: median |")
    print("|---|---|---|---|---|")
    table = {}
    for name, results in runs.items():
        for variant in VARIANTS:
            lit = statistics.median(r[variant]["lit_ms"] for r in results)
            fastest = min(r[variant]["lit_min_ms"] for r in results)
            whole = statistics.median(r[variant]["frame_ms"] for r in results)
            table[f"{name} {variant}"] = {"lit_ms": lit, "lit_min_ms": fastest, "frame_ms": whole}
            print(f"| {name} | {variant} | {lit:.1f} | {fastest:.1f} | {whole:.1f} |")
    checkouts.write_json(args, "bench_light_terms.json", {"runs": runs, "table": table})
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
