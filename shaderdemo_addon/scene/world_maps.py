"""The World as light, in float64 numpy (no Blender here): equirectangular maps in world space,
the diffuse irradiance as spherical harmonics, the sun EEVEE extracts, and the prefiltered
radiance atlas for specular, with the float64 mirrors of world_light_lib.glsl and
world_radiance_lib.glsl the tests compare the GPU with.

Equirectangular as Blender maps it: u = 0.5 - atan2(y, x) / 2 pi, v = 0.5 + asin(z) / pi, rows
bottom-up (Blender's pixel order). EEVEE lights a diffuse surface from the World's L1 harmonics of
its radiance clamped to the World's Sun Threshold, and turns what is above it into a sun light;
ours does the same, with the L2 band as an option (`bands`), measured against EEVEE in
benchmarks/eevee_world_light.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.glsl_source import glsl_define

LEVELS = glsl_define("world_radiance_lib.glsl", "WORLD_LEVELS")  # roughness 0, 0.2, ..., 1
LEVEL0_WIDTH = glsl_define("world_radiance_lib.glsl", "WORLD_LEVEL0_WIDTH")  # the sharpest level
LEVEL_WIDTH = glsl_define("world_radiance_lib.glsl", "WORLD_LEVEL_WIDTH")  # each rougher level
MAX_RADIANCE = 1.0e6  # the largest radiance kept: every sum of the maps stays finite in float32
MAX_BACKGROUND_WIDTH = 2048
MISSING_IMAGE = (1.0, 0.0, 1.0)  # what Blender draws for an image it cannot load


def finite_radiance(rgb) -> np.ndarray:
    """NaN -> 0, negative -> 0, +Inf and huge -> MAX_RADIANCE: what a World map holds."""
    rgb = np.nan_to_num(np.asarray(rgb, dtype=np.float64), nan=0.0, posinf=MAX_RADIANCE, neginf=0.0)
    return np.clip(rgb, 0.0, MAX_RADIANCE)


def texel_directions(width: int, height: int) -> np.ndarray:
    """(height, width, 3) unit directions of the texel centres of an equirectangular map."""
    u = (np.arange(width) + 0.5) / width
    v = (np.arange(height) + 0.5) / height
    phi = (0.5 - u) * 2.0 * np.pi
    theta = (v - 0.5) * np.pi
    cos_t = np.cos(theta)[:, None]
    return np.stack(np.broadcast_arrays(cos_t * np.cos(phi)[None], cos_t * np.sin(phi)[None],
                                        np.sin(theta)[:, None]), axis=-1)


def texel_solid_angles(width: int, height: int) -> np.ndarray:
    """(height, 1) solid angle of each texel of a row: exact, they sum to 4 pi."""
    edges = np.sin((np.arange(height + 1) / height - 0.5) * np.pi)
    return ((edges[1:] - edges[:-1]) * 2.0 * np.pi / width)[:, None]


def direction_to_uv(directions) -> np.ndarray:
    """(..., 2) equirectangular uv of directions (any length; zero: the map's centre)."""
    d = np.asarray(directions, dtype=np.float64)
    flat = np.hypot(d[..., 0], d[..., 1])
    u = np.where(flat > 0.0, 0.5 - np.arctan2(d[..., 1], d[..., 0]) / (2.0 * np.pi), 0.5)
    v = 0.5 + np.arctan2(d[..., 2], flat) / np.pi
    uv = np.stack([u, v], axis=-1)
    return np.where(np.abs(uv) < 2.0, uv, 0.5)  # not finite: the map's centre (as the GLSL)


def sample_bilinear(image, uv) -> np.ndarray:
    """(..., 3) bilinear lookup of an (h, w, 3) map at uv, wrapping in u and clamped in v, the way
    world_radiance_lib.glsl's world_map_bilinear fetches texels."""
    image = np.asarray(image, dtype=np.float64)
    height, width = image.shape[:2]
    p = np.asarray(uv, dtype=np.float64) * (width, height) - 0.5
    base = np.floor(p)
    w = p - base
    x0, y0 = base[..., 0].astype(np.int64), base[..., 1].astype(np.int64)
    out = 0.0
    for dx, dy in ((0, 0), (1, 0), (0, 1), (1, 1)):
        x = np.mod(x0 + dx, width)
        y = np.clip(y0 + dy, 0, height - 1)
        weight = (w[..., 0] if dx else 1.0 - w[..., 0]) * (w[..., 1] if dy else 1.0 - w[..., 1])
        out = out + image[y, x] * weight[..., None]
    return out


def resample_world(image, to_image_direction, width: int) -> np.ndarray:
    """The World in world space, (width / 2, width, 3): each texel's direction through
    `to_image_direction` (the Mapping an Environment Texture applies, (n, 3) -> (n, 3)) into `image`."""
    directions = texel_directions(width, width // 2).reshape(-1, 3)
    uv = direction_to_uv(to_image_direction(directions))
    return finite_radiance(sample_bilinear(image, uv)).reshape(width // 2, width, 3)


def downsample(image, width: int) -> np.ndarray:
    """A world map (w = k x width) averaged over k x k blocks by solid angle; bilinear otherwise."""
    height, full = image.shape[:2]
    k = full // width
    if k * width != full or k * (width // 2) != height:
        directions = texel_directions(width, width // 2)
        return sample_bilinear(image, direction_to_uv(directions))
    weights = texel_solid_angles(full, height)[:, :, None] * np.ones((1, full, 1))
    blocks = (image * weights).reshape(height // k, k, width, k, 3).sum(axis=(1, 3))
    return blocks / weights.reshape(height // k, k, width, k, 1).sum(axis=(1, 3))


def brightness_clamp(radiance, threshold: float) -> np.ndarray:
    """Radiance scaled down where its largest component passes `threshold` (hue kept), as EEVEE
    clamps the World it lights with; threshold <= 0: no clamp (EEVEE's "0 disables")."""
    if threshold <= 0.0:
        return radiance
    peak = np.maximum(np.abs(radiance).max(axis=-1, keepdims=True), 1e-8)
    return radiance * np.clip(threshold / peak, 0.0, 1.0)


@dataclass(frozen=True)
class WorldSun:
    """The light EEVEE takes out of the World above its Sun Threshold: a sun of this irradiance."""

    direction: np.ndarray  # unit, towards the sun
    irradiance: np.ndarray  # rgb at normal incidence (a sun of this strength)


def extract_sun(world, threshold: float) -> tuple[np.ndarray, WorldSun | None]:
    """(the World clamped to `threshold`, the sun made of the rest or None)."""
    clamped = brightness_clamp(world, threshold)
    excess = world - clamped
    if threshold <= 0.0 or not np.any(excess > 0.0):
        return world, None
    height, width = world.shape[:2]
    d_omega = texel_solid_angles(width, height)[..., None]
    irradiance = (excess * d_omega).sum(axis=(0, 1))
    weights = np.linalg.norm(excess, axis=-1, keepdims=True) * d_omega
    direction = (texel_directions(width, height) * weights).sum(axis=(0, 1))
    length = np.linalg.norm(direction)
    if length <= 0.0 or not np.all(np.isfinite(irradiance)):
        return world, None
    return clamped, WorldSun(direction / length, finite_radiance(irradiance))


SH_BASIS = np.array([0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548, 0.315392, 1.092548, 0.546274])
SH_LAMBERT = np.array([np.pi, *[2.0 * np.pi / 3.0] * 3, *[np.pi / 4.0] * 5])  # cosine lobe, by band


def sh_polynomials(directions) -> np.ndarray:
    """(..., 9) the polynomials world_ambient() multiplies its coefficients by: 1, y, z, x, xy, yz,
    3z^2 - 1, xz, x^2 - y^2 (the real SH basis without its constants)."""
    d = np.asarray(directions, dtype=np.float64)
    x, y, z = d[..., 0], d[..., 1], d[..., 2]
    return np.stack([np.ones_like(x), y, z, x, x * y, y * z, 3.0 * z * z - 1.0, x * z, x * x - y * y], axis=-1)


def project_sh(world) -> np.ndarray:
    """(9, 3) the L2 spherical-harmonic projection of a world map's radiance (solid-angle exact)."""
    height, width = world.shape[:2]
    basis = sh_polynomials(texel_directions(width, height)) * SH_BASIS
    weighted = world * texel_solid_angles(width, height)[..., None]
    return np.einsum("hwk,hwc->kc", basis, weighted)


def diffuse_coefficients(sh, bands: int = 1) -> np.ndarray:
    """(9, 3) what world_ambient() multiplies the polynomials by: a white diffuse surface's light
    (irradiance / pi) from `sh`, up to band `bands` (1: EEVEE's, 2: L2), the basis constants folded in."""
    coefficients = sh * (SH_LAMBERT / np.pi * SH_BASIS)[:, None]
    coefficients[4 if bands < 2 else 9:] = 0.0
    return coefficients


def diffuse_reference(coefficients, normals) -> np.ndarray:
    """float64 mirror of world_ambient(): max(coefficients . polynomials(n), 0)."""
    return np.maximum(sh_polynomials(normals) @ np.asarray(coefficients, dtype=np.float64), 0.0)


def ggx_prefilter(world, roughness: float, width: int) -> np.ndarray:
    """(width / 2, width, 3) the radiance a GGX lobe of `roughness` (alpha = roughness^2) around each
    texel's direction sees, n = v = r (the split-sum assumption), integrated over `world`'s texels."""
    height = world.shape[0]
    source = world.reshape(-1, 3).astype(np.float32)
    in_dirs = texel_directions(world.shape[1], height).reshape(-1, 3).astype(np.float32)
    in_omega = np.broadcast_to(texel_solid_angles(world.shape[1], height), world.shape[:2]).reshape(-1)
    out_dirs = texel_directions(width, width // 2).reshape(-1, 3).astype(np.float32)
    alpha2 = np.float32(max(roughness, 1e-3) ** 4)
    omega = (in_omega / np.pi).astype(np.float32)  # D's 1 / pi folded in (a common factor)
    out = np.empty((len(out_dirs), 3))
    for start in range(0, len(out_dirs), 512):  # 512 x the source's texels at a time (memory)
        cos = np.clip(out_dirs[start:start + 512] @ in_dirs.T, -1.0, 1.0)
        denominator = (1.0 + cos) * (0.5 * (alpha2 - 1.0)) + 1.0
        weight = np.maximum(cos, 0.0) * omega / (denominator * denominator)
        total = weight @ source
        out[start:start + 512] = total / np.maximum(weight.sum(axis=1, dtype=np.float64), 1e-30)[:, None]
    return out.reshape(width // 2, width, 3)


def level_origin(level: int) -> tuple[int, int]:
    """Where level `level` starts in the radiance atlas: level 0 on the bottom row, the rest in a
    row above it (world_radiance_lib.glsl: world_level_origin)."""
    return (0, 0) if level == 0 else ((level - 1) * LEVEL_WIDTH, LEVEL0_WIDTH // 2)


def level_width(level: int) -> int:
    return LEVEL0_WIDTH if level == 0 else LEVEL_WIDTH


ATLAS_SHAPE = (LEVEL0_WIDTH // 2 + LEVEL_WIDTH // 2, max(LEVEL0_WIDTH, (LEVELS - 1) * LEVEL_WIDTH), 3)


def radiance_atlas(world) -> np.ndarray:
    """(h, w, 3) the prefiltered radiance levels packed into one image (level_origin)."""
    atlas = np.zeros(ATLAS_SHAPE)
    sharp = downsample(world, LEVEL0_WIDTH)
    fine = downsample(sharp, 2 * LEVEL_WIDTH)  # the sharpest rough level's source (2.8 degree texels)
    coarse = downsample(fine, LEVEL_WIDTH)  # the others' (lobes of 9 degrees and more)
    for level in range(LEVELS):
        width = level_width(level)
        image = sharp if level == 0 else ggx_prefilter(fine if level == 1 else coarse, level / (LEVELS - 1), width)
        x, y = level_origin(level)
        atlas[y:y + width // 2, x:x + width] = image
    return atlas


def level_image(atlas, level: int) -> np.ndarray:
    x, y = level_origin(level)
    width = level_width(level)
    return atlas[y:y + width // 2, x:x + width]


def radiance_reference(atlas, directions, roughness) -> np.ndarray:
    """float64 mirror of world_radiance(direction, roughness): the two levels around
    roughness x (LEVELS - 1), each bilinear, mixed."""
    uv = direction_to_uv(directions)
    roughness = np.asarray(roughness, dtype=np.float64)
    lod = np.where(roughness > 0.0, np.minimum(roughness, 1.0), 0.0) * (LEVELS - 1)  # NaN: 0
    lod = np.broadcast_to(lod, uv.shape[:-1])
    low = np.floor(lod).astype(np.int64)
    out = np.zeros(uv.shape[:-1] + (3,))
    for level in range(LEVELS):
        image = level_image(atlas, level)
        weight = np.where(low == level, 1.0 - (lod - low), 0.0) + np.where(low + 1 == level, lod - low, 0.0)
        if np.any(weight > 0.0):
            out += sample_bilinear(image, uv) * weight[..., None]
    return out


def background_width(image_width: int) -> int:
    """The world-space background's width: the image's rounded to a multiple of LEVEL0_WIDTH."""
    return int(np.clip(round(image_width / LEVEL0_WIDTH), 1, MAX_BACKGROUND_WIDTH // LEVEL0_WIDTH)) * LEVEL0_WIDTH
