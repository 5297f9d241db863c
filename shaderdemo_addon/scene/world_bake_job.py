"""Run by scene/world_bake.py in a Blender process of its own (not imported by the add-on): renders
the World of a .blend with Cycles through an equirectangular camera into an .npy of its radiance.

Arguments after `--`: the .blend, the World's name, the .npy to write, the width, the samples. A box
pixel filter one texel wide makes each texel the mean radiance over it (a sun disc smaller than a
texel keeps its energy); no denoising, the Standard view transform (the EXR holds linear radiance).
"""

import math
import os
import sys

import bpy
import numpy as np


def main(blend: str, world_name: str, out: str, width: int, samples: int) -> None:
    bpy.ops.wm.read_factory_settings(use_empty=True)
    with bpy.data.libraries.load(blend) as (source, target):
        target.worlds = [world_name]
    scene = bpy.context.scene
    scene.world = target.worlds[0]
    camera = bpy.data.cameras.new("bake")
    camera.type = "PANO"
    if hasattr(camera, "panorama_type"):
        camera.panorama_type = "EQUIRECTANGULAR"
    else:  # before Blender 4.0 the panorama settings were Cycles'
        camera.cycles.panorama_type = "EQUIRECTANGULAR"
    ob = bpy.data.objects.new("bake", camera)
    ob.rotation_euler = (math.pi / 2.0, 0.0, -math.pi / 2.0)  # image u, v as Blender's equirectangular map
    scene.collection.objects.link(ob)
    scene.camera = ob
    render = scene.render
    render.engine = "CYCLES"
    render.resolution_x, render.resolution_y, render.resolution_percentage = width, width // 2, 100
    scene.cycles.device = "CPU"
    scene.cycles.samples = samples
    scene.cycles.use_denoising = False
    scene.cycles.pixel_filter_type = "BOX"
    scene.cycles.filter_width = 1.0
    scene.view_settings.view_transform = "Standard"
    exr = os.path.splitext(out)[0] + ".exr"
    render.image_settings.file_format = "OPEN_EXR"
    render.image_settings.color_depth = "32"
    render.filepath = exr
    bpy.ops.render.render(write_still=True)
    image = bpy.data.images.load(exr)
    pixels = np.empty(image.size[0] * image.size[1] * 4, np.float32)
    image.pixels.foreach_get(pixels)
    np.save(out, pixels.reshape(image.size[1], image.size[0], 4)[..., :3])


if __name__ == "__main__":
    args = sys.argv[sys.argv.index("--") + 1:]
    main(args[0], args[1], args[2], int(args[3]), int(args[4]))
