"""Area lights (area_light_lib.glsl, effects/local_lights/area.py): the float64 reference against an
independent quadrature of the light's surface, the GPU against the reference on a floor and a Principled
sphere, the hard values, the shadow, the render passes, and what a frame without area lights compiles."""

from __future__ import annotations

import math

import bpy
import numpy as np
import pytest

from helpers import area_light_cases as cases
from helpers import principled_cases
from helpers.scenes import link, unit

from shaderdemo_addon.effects.local_lights import area
from shaderdemo_addon.scene.lights import LocalLight

# float32 shading of the same sums (each edge's arc, the clipping): 1e-3 of the brightest pixel
RELATIVE_TOLERANCE = 1e-3


def quadrature(light, point, normal, steps: int = 800) -> float:
    """The projected solid angle of the light's true shape (a rectangle or an ellipse, not our 16-gon) at
    `point` about `normal`: cos x cos / d^2 summed over a midpoint grid of its surface, the part below
    the horizon left out."""
    s = (np.arange(steps) + 0.5) / steps * 2 - 1
    u, v = np.meshgrid(s, s)
    inside = (u * u + v * v <= 1.0) if light.ellipse else np.ones_like(u, bool)
    samples = light.position + u[..., None] * light.half_x + v[..., None] * light.half_y - point
    d2 = np.sum(samples * samples, axis=-1)
    cos_surface = np.maximum(samples @ normal, 0.0) / np.sqrt(d2)
    cos_light = np.maximum(-(samples @ light.axis), 0.0) / np.sqrt(d2)
    cell = 4.0 * np.linalg.norm(np.cross(light.half_x, light.half_y)) / steps**2
    return float(np.sum(np.where(inside, cos_surface * cos_light / d2, 0.0)) * cell)


def light_at(shape, half_x, half_y, position=(0.0, 0.0, 1.0)) -> LocalLight:
    """A light of these half-axes shining along -(half_x x half_y) (its -Z, as Blender's frame has it)."""
    half_x, half_y = np.array(half_x, float), np.array(half_y, float)
    return LocalLight(name="L", kind="AREA", position=np.array(position, float), axis=-unit(np.cross(half_x, half_y)),
                      color=np.ones(3), radius=1.0, one_minus_cos_half=3.0, blend_width=0.0, range=-1.0,
                      falloff="INVERSE_SQUARE", specular_strength=0.0, specular_hardness=1.0,
                      half_x=half_x, half_y=half_y, ellipse=shape == "ELLIPSE")


# (shape, half_x, half_y, light centre, the point's normal) seen from the origin: facing, tilted, crossing the
# horizon
GEOMETRY = {
    "square_above": ("SQUARE", (0.5, 0, 0), (0, 0.5, 0), (0, 0, 1), (0, 0, 1)),
    "rectangle_tilted": ("SQUARE", (0.8, 0, 0.3), (0, 0.2, 0), (0.6, 0.1, 1.2), (0, 0, 1)),
    "square_crossing_the_horizon": ("SQUARE", (0, 1.0, 0), (0, 0, 1.0), (1.2, 0.2, 0.3), (0, 0, 1)),
    "square_beside_a_tilted_normal": ("SQUARE", (0.5, 0, 0), (0, 0.5, 0), (0.3, 0, 1), unit((1, 0, 0.2))),
    "ellipse_far": ("ELLIPSE", (1.0, 0, 0), (0, 0.25, 0), (0, 0, 3), (0, 0, 1)),
    "ellipse_near": ("ELLIPSE", (1.0, 0, 0), (0, 0.6, 0), (0.2, 0, 0.5), (0, 0, 1)),
    "ellipse_crossing_the_horizon": ("ELLIPSE", (0, 0.8, 0), (0, 0, 0.8), (1.0, 0, 0.2), (0, 0, 1)),
}


@pytest.mark.parametrize("name", sorted(GEOMETRY))
def test_the_reference_is_the_projected_solid_angle(name):
    """Rectangles exactly (to the quadrature's 2e-4); ellipses as the 16-gon of their area, to 0.6 %."""
    shape, half_x, half_y, position, normal = GEOMETRY[name]
    light = light_at(shape, half_x, half_y, position)
    got = float(area.projected_solid_angle(area.polygon(light), np.zeros((1, 3)), np.array([normal]))[0])
    expected = quadrature(light, np.zeros(3), np.asarray(normal, float))
    assert expected > 1e-3
    assert got == pytest.approx(expected, rel=6e-3 if shape == "ELLIPSE" else 2e-4)


def test_a_facing_disk_matches_its_closed_form():
    """A disk of radius r at height h straight above: pi r^2 / (h^2 + r^2)."""
    for r, h in ((0.5, 1.0), (1.0, 0.2), (0.05, 3.0)):
        light = light_at("ELLIPSE", (r, 0, 0), (0, r, 0), (0, 0, h))
        got = float(area.projected_solid_angle(area.polygon(light), np.zeros((1, 3)), np.array([[0.0, 0.0, 1.0]]))[0])
        assert got == pytest.approx(math.pi * r * r / (h * h + r * r), rel=5e-3)


CASES = {
    "square": dict(shape="SQUARE"),
    "rectangle_scaled": dict(shape="RECTANGLE", size=2.0, size_y=0.4, scale=(1.0, 2.0, 1.0)),
    "disk": dict(shape="DISK", size=1.5),
    "ellipse": dict(shape="ELLIPSE", size=3.0, size_y=0.5),
    "crossing_the_floor": dict(shape="SQUARE", size=3.0, location=(1.0, 0.0, 0.5), aim_at=(-1.0, 0.0, 0.8)),
    "grazing": dict(shape="RECTANGLE", size=4.0, size_y=1.0, location=(0.0, 0.0, 0.3), aim_at=(4.0, 0.5, 0.2)),
    "size_0.1_mm": dict(shape="SQUARE", size=1e-4),  # drawn 1 mm across: the same light
    "huge_100_m": dict(shape="SQUARE", size=100.0, location=(0.0, 0.0, 1.0), aim_at=(0.0, 0.0, 0.0)),
    "ellipse_axis_0.01_mm": dict(shape="ELLIPSE", size=2.0, size_y=1e-5),
    "custom_distance": dict(shape="DISK", size=1.0, distance=3.0, power=600.0),
    "diffuse_factor": dict(shape="SQUARE", diffuse=0.4),
    "on_the_floor": dict(shape="SQUARE", size=2.0, location=(0.0, 0.0, 0.0), aim_at=(0.0, 0.0, -1.0)),
}


@pytest.mark.parametrize("units", ["BLENDER", "ORIGINAL"])
@pytest.mark.parametrize("case", sorted(CASES))
def test_gpu_matches_the_reference_on_a_floor(addon, scene, case, units):
    cases.floor_scene(scene, units)
    ob = cases.area_light(scene, **CASES[case])
    image = addon.render_image(scene)[..., :3]
    expected = cases.floor_reference([cases.expected_light(ob)])
    assert np.isfinite(image).all()
    error = np.abs(image - expected)
    assert error.max() <= RELATIVE_TOLERANCE * max(expected.max(), 1e-3), (case, error.max(), expected.max())
    if case != "on_the_floor":
        assert expected.max() > 1e-3  # the light reached the floor
    assert not any("area light" in w for w in addon.last_frame_stats()["warnings"])


@pytest.mark.parametrize("shape, size, size_y, scale", [("SQUARE", 0.0, 1.0, 1.0), ("ELLIPSE", 2.0, 0.0, 1.0),
                                                        ("RECTANGLE", 1.0, 1.0, 0.0)])
def test_a_light_of_size_0_lights_nothing_as_in_eevee(addon, scene, shape, size, size_y, scale):
    cases.floor_scene(scene)
    cases.area_light(scene, shape=shape, size=size, size_y=size_y, scale=(1.0, scale, 1.0), power=5000.0)
    image = addon.render_image(scene)[..., :3]
    assert np.isfinite(image).all() and image.max() == 0.0
    assert addon.last_frame_stats()["local_lights"] == 0


def test_a_light_facing_away_or_behind_the_floor_lights_nothing(addon, scene):
    cases.floor_scene(scene)
    ob = cases.area_light(scene, location=(0.0, 0.0, 1.0), aim_at=(0.0, 0.0, 2.0), power=5000.0)
    assert np.abs(addon.render_image(scene)[..., :3]).max() == 0.0
    ob.location, ob.rotation_euler = (0.0, 0.0, -1.0), (0.0, 0.0, 0.0)  # below the floor, facing down
    assert np.abs(addon.render_image(scene)[..., :3]).max() == 0.0


@pytest.mark.parametrize("metallic, roughness", [(0.0, 0.0), (1.0, 0.0), (0.0, 0.4), (1.0, 0.4), (1.0, 1.0)])
def test_a_principled_sphere_matches_the_reference(addon, scene, metallic, roughness):
    """Per pixel of the inner disc, of the brightest reference pixel (the highlight is HDR: up to ~50): the
    mean error 1e-3 and 5e-3 at 99 % of the pixels (the mesh's 128 x 64 facets against the exact sphere);
    roughness 0, a mirror of the light whose edge moves with the facets' normals: finite and lit."""
    sphere = principled_cases.build(scene)
    scene.shaderdemo.sampling.render_samples = 1
    cases.set_highlight_case(scene, sphere, dict(shape="SQUARE", metallic=metallic, roughness=roughness))
    image = addon.render_image(scene)[..., :3]
    reference = principled_cases.reference(scene)
    inner, _, _ = principled_cases.discs()
    assert np.isfinite(image).all()
    error = np.abs(image - reference)[inner] / reference[inner].max()
    if roughness > 0:
        assert error.mean() < 1e-3 and np.percentile(error, 99) < 5e-3, (error.mean(), np.percentile(error, 99))
    assert image[inner].max() > 0.05


def test_a_frame_without_area_lights_compiles_none(addon, scene):
    """The surface variant of a frame with a spot light only is the one without area-light code (its name
    as before area lights); one area light compiles the variant 'area=1'."""
    from helpers.renders import fresh_shader_cache
    from shaderdemo_addon.render.renderer import last_frame_stats

    cases.floor_scene(scene)
    spot = bpy.data.lights.new("Spot", "SPOT")
    link(scene, "Spot", spot).location = (0.0, 0.0, 3.0)
    fresh_shader_cache()
    addon.render_image(scene)
    compiled = last_frame_stats()["shaders_compiled"]
    assert any("local=1" in name for name in compiled) and not any("area=" in name for name in compiled)
    cases.area_light(scene)
    addon.render_image(scene)
    assert any("local=1" in name and "area=1" in name for name in last_frame_stats()["shaders_compiled"])


def brute_force_highlight(light, n, v, roughness: float, steps: int = 56) -> np.ndarray:
    """Per point: the GGX highlight per unit reflectance integrated over a midpoint grid of the (square)
    light's surface, each patch a point light of colour / A x cos x dA / d^2."""
    from shaderdemo_addon.effects.lit.bsdf import light_specular

    s = (np.arange(steps) + 0.5) / steps * 2 - 1
    u, w = (g.ravel() for g in np.meshgrid(s, s))
    patches = light.position + u[:, None] * light.half_x + w[:, None] * light.half_y
    total = np.zeros(len(n))
    for chunk in np.array_split(patches, 16):
        to = chunk[None] - n[:, None]  # the points are the unit sphere's: position = normal
        d2 = np.sum(to * to, axis=-1)
        l = to / np.sqrt(d2)[..., None]
        cos_light = np.maximum(-(l @ light.axis), 0.0)
        spec = light_specular(np.broadcast_to(n[:, None], l.shape), np.broadcast_to(v[:, None], l.shape), l,
                              roughness, 0.0)
        total += np.sum(spec * cos_light / d2, axis=-1)
    return total * light.color[0] / steps**2  # (colour / A) x dA, dA = A / steps^2


@pytest.mark.parametrize("roughness, mean_error, pixel_error", [(0.1, 0.01, 0.3), (0.3, 0.03, 0.15),
                                                                 (0.6, 0.02, 0.02), (1.0, 0.01, 0.01)])
def test_the_highlight_is_near_its_integral_over_the_light(roughness, mean_error, pixel_error):
    """The sphere's highlight (principled_cases' view) under a 1 m square 4.7 m away, per unit reflectance:
    ours against the brute-force integral over the light, the mean over the disc and the mean per-pixel
    error (of the mean). Measured: 0.4 / 2.3 / 1.1 / 0.7 % and 0.24 / 0.13 / 0.014 / 0.008; the lobe
    widened alone was 0.77 per pixel at roughness 0.1 (a round blob for a square light), the representative
    point alone 5 % too dim from roughness 0.3."""
    from shaderdemo_addon.effects.lit.bsdf import light_alpha2, light_specular

    towards = unit(principled_cases.LIGHT_AT)
    side = unit(np.cross(towards, [0.0, 0.0, 1.0]))
    light = light_at("SQUARE", 0.5 * side, 0.5 * np.cross(towards, side), principled_cases.LIGHT_AT)
    light = LocalLight(**{**light.__dict__, "radius": math.sqrt(1.0 / math.pi)})
    inner, _, normals = principled_cases.discs()
    n = normals[inner]
    v = np.broadcast_to([0.0, 0.0, 1.0], n.shape)
    l, centre, radiance, source = area.area_highlight_light(n, n, v, light)
    a2 = light_alpha2(roughness, 0.0)
    own, karis = a2 / light_alpha2(roughness, source), a2 / (np.sqrt(a2) + 0.5 * source) ** 2
    ours = (own * light_specular(n, v, centre, roughness, source)
            + (1 - own) * karis * light_specular(n, v, l, roughness, 0.0)) * radiance[:, 0]
    truth = brute_force_highlight(light, n, v, roughness)
    assert abs(ours.mean() / truth.mean() - 1.0) < mean_error
    assert np.abs(ours - truth).mean() / truth.mean() < pixel_error


def test_its_widget_is_its_outline(addon, scene):
    """Light widgets in the render: an area light's outline (a 2 m square seen from above: lines through its
    corners, none inside it away from its normal's line, which points at the camera's centre)."""
    cases.floor_scene(scene)
    cases.area_light(scene, size=2.0, location=(0.0, 0.0, 2.0), aim_at=(0.0, 0.0, 0.0), roll=0.0)
    plain = addon.render_image(scene)
    scene.shaderdemo.widgets.in_render = True
    changed = np.any(np.abs(addon.render_image(scene) - plain) > 1e-6, axis=-1)
    size, scale = cases.FLOOR_SIZE, cases.FLOOR_SCALE
    px = lambda x, y: (int((scale / 2 - y) / scale * size), int((x + scale / 2) / scale * size))  # noqa: E731
    for x, y in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0), (0.0, 1.0), (1.0, 0.0)):
        r, c = px(x, y)
        assert changed[r - 1:r + 2, c - 1:c + 2].any(), (x, y)
    r, c = px(0.5, 0.5)
    assert not changed[r - 2:r + 3, c - 2:c + 3].any()
