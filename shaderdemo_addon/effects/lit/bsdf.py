"""The Principled BSDF as EEVEE draws it, in float64: the split-sum table (GGX with height-correlated
Smith visibility, integrated over the reflected directions once, as EEVEE's utility LUT), the closure
weights of a Principled node (metallic, dielectric specular from IOR / Specular IOR Level / Specular
Tint, transmission, diffuse), multiple-scattering compensation, and a light's GGX highlight.

principled_lib.glsl mirrors `closures` and `light_specular`; the table is uploaded once as a texture
(LUT_SIZE x LUT_SIZE, RGBA32F: the scale, bias and F82 terms of the split sum, and the albedo).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from ...scene.principled import Bsdf, dielectric_f0, f0_from_ior

LUT_SIZE = 64  # texels a side: x roughness, y sqrt(1 - N.V) (EEVEE's parametrisation)
SAMPLES = 32  # a side of the stratified grid of half-vectors integrated per texel (1024)
MIN_COS = 1e-4  # N.V at the grazing row (0 is a 0/0)
F82_COS = 1.0 / 7.0  # the F82-Tint model's angle (cos 82 deg)


def smith_visibility(n_dot_l, n_dot_v, a2):
    """Height-correlated Smith G2 / (4 N.L N.V) of GGX with alpha^2 = a2."""
    lam_v = n_dot_l * np.sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2)
    lam_l = n_dot_v * np.sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2)
    return 0.5 / np.maximum(lam_v + lam_l, 1e-30)


def ggx_d(n_dot_h, a2):
    t = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0
    return a2 / np.maximum(np.pi * t * t, 1e-30)


def split_sum(n_dot_v, roughness, samples: int = SAMPLES) -> np.ndarray:
    """(..., 3): the integrals over reflected directions of GGX x N.L (F = 1) times (1 - Fc), Fc and
    V.H (1 - V.H)^6 (the F82-Tint term), Fc = (1 - V.H)^5: reflectance = F0 x [0] + F90 x [1] (EEVEE's
    split sum). Stratified importance sampling of the half-vector by D(h) N.H."""
    mu = np.clip(np.asarray(n_dot_v, np.float64), MIN_COS, 1.0)[..., None]
    a2 = np.maximum(np.asarray(roughness, np.float64) ** 4, 1e-12)[..., None]
    u = (np.arange(samples) + 0.5) / samples
    u1, u2 = (g.ravel() for g in np.meshgrid(u, u))
    cos_h = np.sqrt((1.0 - u1) / (1.0 + (a2 - 1.0) * u1))  # GGX's N.H for u1
    sin_h = np.sqrt(np.maximum(1.0 - cos_h * cos_h, 0.0))
    phi = 2.0 * np.pi * u2
    v_x, v_z = np.sqrt(1.0 - mu * mu), mu  # V in the x-z plane
    v_dot_h = np.clip(v_x * sin_h * np.cos(phi) + v_z * cos_h, 0.0, 1.0)
    n_dot_l = 2.0 * v_dot_h * cos_h - v_z
    ok = n_dot_l > 0.0
    n_dot_l = np.where(ok, n_dot_l, 0.0)
    # estimator of f N.L / pdf with pdf = D N.H / (4 V.H): 4 Vis N.L V.H / N.H
    weight = np.where(ok, 4.0 * smith_visibility(n_dot_l, mu, a2) * n_dot_l * v_dot_h / np.maximum(cos_h, 1e-30), 0.0)
    fc = (1.0 - v_dot_h) ** 5
    out = np.stack([weight * (1.0 - fc), weight * fc, weight * v_dot_h * (1.0 - v_dot_h) ** 6], axis=-1)
    return out.mean(axis=-2)


@lru_cache(maxsize=1)
def lut() -> np.ndarray:
    """(LUT_SIZE, LUT_SIZE, 4) float32, row y = sqrt(1 - N.V) from 0 to 1 at texel centres, column x =
    roughness: the split sum's three terms and their albedo (scale + bias). Made once (~0.3 s)."""
    t = np.linspace(0.0, 1.0, LUT_SIZE)
    rough, s = np.meshgrid(t, t)
    terms = split_sum(1.0 - s * s, rough)
    return np.concatenate([terms, terms[..., :1] + terms[..., 1:2]], axis=-1).astype(np.float32)


def lut_lookup(n_dot_v, roughness) -> np.ndarray:
    """Bilinear lookup of lut() as the GPU samples it (texel centres at 0 and 1: the ends exact)."""
    table = lut().astype(np.float64)
    x = np.clip(np.asarray(roughness, np.float64), 0.0, 1.0) * (LUT_SIZE - 1)
    y = np.sqrt(np.clip(1.0 - np.asarray(n_dot_v, np.float64), 0.0, 1.0)) * (LUT_SIZE - 1)
    x0, y0 = np.minimum(np.floor(x).astype(int), LUT_SIZE - 2), np.minimum(np.floor(y).astype(int), LUT_SIZE - 2)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    return ((table[y0, x0] * (1 - fx) + table[y0, x0 + 1] * fx) * (1 - fy)
            + (table[y0 + 1, x0] * (1 - fx) + table[y0 + 1, x0 + 1] * fx) * fy)


def single_scatter(f0, f90, terms) -> np.ndarray:
    """F0 x scale + F90 x bias. A dielectric's (EEVEE's multiple-scattering term for it counts its
    transmission too: its reflection and refraction lose < 1 % together, left out here)."""
    return np.asarray(f0, np.float64) * terms[..., :1] + np.asarray(f90, np.float64) * terms[..., 1:2]


def multiscatter(f0, f90, terms) -> np.ndarray:
    """EEVEE's F_brdf_multi_scatter: the single-scatter reflectance over 1 - (1 - E) F_avg."""
    f0, f90 = np.asarray(f0, np.float64), np.asarray(f90, np.float64)
    single = single_scatter(f0, f90, terms)
    e_ms = 1.0 - (terms[..., :1] + terms[..., 1:2])
    return single / (1.0 - e_ms * (f0 + (f90 - f0) / 21.0))


def closures(base, bsdf: Bsdf, n_dot_v) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(diffuse colour, specular reflectance, transmittance) rgb at each N.V (...): the weights EEVEE's
    Principled gives its diffuse, reflection and refraction closures (multiple scattering on)."""
    base = np.asarray(base, np.float64)[..., :3]
    terms = lut_lookup(n_dot_v, bsdf.roughness)
    tint = np.asarray(bsdf.specular_tint, np.float64)[:3]
    metallic = min(max(bsdf.metallic, 0.0), 1.0)
    weight = 1.0
    # metallic: F82-Tint with F0 the base colour, F82 the tint
    metal = multiscatter(base, 1.0, terms)
    f = 6.0 / 7.0
    schlick = base + (1.0 - base) * f ** 5
    metal = metal - schlick * (7.0 / f ** 6) * (1.0 - np.minimum(tint, 1.0)) * terms[..., 2:3]
    reflection = metallic * metal
    weight *= 1.0 - metallic
    transmission = min(max(bsdf.transmission, 0.0), 1.0)
    glass = single_scatter(np.clip(f0_from_ior(bsdf.ior) * tint, 0.0, 1.0), glass_f90(bsdf.ior), terms)
    reflection = reflection + weight * transmission * glass
    transmittance = weight * transmission * base * np.clip(1.0 - glass.max(axis=-1, keepdims=True), 0.0, 1.0)
    weight *= 1.0 - transmission
    f0 = dielectric_f0(bsdf.ior, bsdf.specular_level)
    dielectric = single_scatter(np.clip(f0 * tint, 0.0, 1.0), glass_f90(ior_of_f0(f0, bsdf.ior)), terms)
    reflection = reflection + weight * dielectric
    weight = weight * np.clip(1.0 - dielectric.max(axis=-1, keepdims=True), 0.0, 1.0)
    return weight * base, reflection, transmittance


def ior_of_f0(f0: float, ior: float) -> float:
    """The IOR whose F0 is f0 (on the side of 1 that `ior` is), as Blender's Specular IOR Level rescales it."""
    root = np.sqrt(min(max(f0, 0.0), 0.99))
    eta = (1.0 + root) / (1.0 - root)
    return float(1.0 / eta if ior < 1.0 else eta)


def glass_f90(ior: float) -> float:
    """EEVEE's F90 of a dielectric: 1 from IOR ~1.33 up, falling to 0 at IOR 1 (no hard step there)."""
    if ior <= 1.0:
        return 1.0 if ior < 1.0 else 0.0
    return float(min(max(2.33 / 0.33 * (ior - 1.0) / (ior + 1.0), 0.0), 1.0))


def light_alpha2(roughness: float, source_angle) -> np.ndarray:
    """GGX alpha^2 widened by a light's angular radius (a sun's Angle / 2, a sphere's asin(r / d)):
    the lobe convolved with the source, so a mirror still reflects a light of a size."""
    a = roughness * roughness
    return np.maximum(a * a + 0.25 * np.asarray(source_angle, np.float64) ** 2, 1e-7)


def light_specular(normals, view_dirs, to_light, roughness: float, source_angle) -> np.ndarray:
    """(...): a light's highlight per unit reflectance and unit irradiance at normal incidence: GGX x
    height-correlated Smith x N.L over the lobe's albedo (the reflectance, with its Fresnel and multiple
    scattering, multiplies it, as EEVEE's LTC lights do), for unit vectors (..., 3). The albedo is the
    material's lobe's (one lookup a point: a widened lobe's differs only near roughness 0, both ~1)."""
    n, v, l = (np.asarray(a, np.float64) for a in (normals, view_dirs, to_light))
    h = v + l
    h = h / np.maximum(np.linalg.norm(h, axis=-1, keepdims=True), 1e-12)
    n_dot_l = np.sum(n * l, axis=-1)
    n_dot_v = np.clip(np.sum(n * v, axis=-1), MIN_COS, 1.0)
    n_dot_h = np.clip(np.sum(n * h, axis=-1), 0.0, 1.0)
    a2 = light_alpha2(roughness, source_angle)
    albedo = lut_lookup(n_dot_v, roughness)[..., 3]
    lit = n_dot_l > 0.0
    n_dot_l = np.where(lit, n_dot_l, 0.0)
    value = ggx_d(n_dot_h, a2) * smith_visibility(n_dot_l, n_dot_v, a2) * n_dot_l / np.maximum(albedo, 1e-4)
    return np.where(lit, np.pi * value, 0.0)
