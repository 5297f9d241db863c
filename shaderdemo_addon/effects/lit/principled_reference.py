"""float64 reference of principled_lib.glsl's principled_shading: the colour of Lit points with a Principled
material under the frame's suns, spot, point and area lights and a uniform World (no shadows), for the tests and
benchmarks/eevee_principled.py."""

from __future__ import annotations

import numpy as np

from ...draw.frame_data import finite_color
from ..local_lights import local_light_at
from ..local_lights.area import area_diffuse, area_highlight_light
from .bsdf import closures, light_alpha2, light_specular


def principled_reference(normals, positions, view_dirs, base, bsdf, suns=(), local_lights=(), ambient=(0, 0, 0),
                         saturate: bool = False) -> np.ndarray:
    """(..., 3) colour: diffuse colour x (lights' N.L x colour + World) + reflectance x (lights' GGX
    highlights + World) + transmittance x World, for unit normals and view directions (..., 3)."""
    n, p, v = (np.asarray(a, np.float64) for a in (normals, positions, view_dirs))
    diffuse_color, reflection, transmittance = closures(base, bsdf, np.clip(np.sum(n * v, axis=-1), 1e-4, 1.0))
    diffuse = np.zeros(n.shape)
    specular = np.zeros(n.shape)
    for sun in suns:
        l = np.broadcast_to(np.asarray(sun.direction_to_light, np.float64), n.shape)
        n_dot_l = np.clip(np.sum(n * l, axis=-1), 0.0, None)[..., None]
        color = finite_color(sun.color)
        diffuse += n_dot_l * finite_color(color * sun.diffuse_factor)
        source = np.sin(min(max(sun.angle, 0.0), np.pi) / 2.0)
        specular += light_specular(n, v, l, bsdf.roughness, source)[..., None] * finite_color(color * sun.specular_factor)
    for light in local_lights:
        if light.kind == "AREA":  # effects/local_lights/area.py
            diffuse += area_diffuse(n, p, light)
            l, centre, radiance, source = area_highlight_light(p, n, v, light)
            a2 = light_alpha2(bsdf.roughness, 0.0)
            own, karis = a2 / light_alpha2(bsdf.roughness, source), a2 / (np.sqrt(a2) + 0.5 * source) ** 2
            lobe = (own * light_specular(n, v, centre, bsdf.roughness, source)
                    + (1.0 - own) * karis * light_specular(n, v, l, bsdf.roughness, 0.0))
            specular += (lobe * light.specular_factor)[..., None] * radiance
            continue
        l, radiance, d = local_light_at(p, light)
        n_dot_l = np.clip(np.sum(n * l, axis=-1), 0.0, None)[..., None]
        diffuse += n_dot_l * light.diffuse_factor * radiance
        source = np.minimum(light.radius / np.maximum(d, 1e-20), 1.0)
        specular += (light_specular(n, v, l, bsdf.roughness, source) * light.specular_factor)[..., None] * radiance
    world = finite_color(ambient)[:3]
    color = diffuse_color * (diffuse + world) + reflection * (specular + world) + transmittance * world
    return np.clip(color, 0.0, 1.0) if saturate else np.clip(color, 0.0, 1e30)
