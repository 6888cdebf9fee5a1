"""The GGX lobe as a BRDF, for what rays cannot find: the highlights of lights on rough
surfaces, and Multiscatter GGX's energy compensation (NumPy reference; core/kernels/
microfacet.py is the same math compiled).

A rough lobe reflects R(wo·h) · D(h) · G2(wo, wi) / (4 cos θo cos θi) with h the half vector,
D the GGX distribution, G2 Smith's height-correlated shadowing-masking and R what the glossy
rays weigh at a microfacet normal (core/reference/scatter.py Lobe): constant + layer·F(wo·h,
η). Sampling that lobe by visible normals gives exactly the glossy rays' weight R·G2/G1, so
a light and a ray see one lobe.

Multiscatter GGX (Cycles' default) gives back what single scatter loses: the lobe is scaled
by 1 + F_ms·(1 − E)/E, E = E(cos θo, r) the single-scatter albedo, F_ms = F_ss·E_avg /
(1 − F_ss·(1 − E_avg)) and F_ss the lobe's mean Fresnel (Kulla & Conty 2017, Turquin 2019;
the form Cycles' microfacet_ggx_preserve_energy uses). A white lobe (F_ss = 1) then keeps
all the energy at any roughness. The tables come from core/reference/ggx_albedo.py.
"""
from __future__ import annotations

import math

import numpy as np

from ..optics import dot, fresnel_dielectric, normalize
from .ggx_albedo_table import ALBEDO, AVERAGE
from .glossy import smith_lambda

TABLE_SIZE = ALBEDO.shape[0]
SMALLEST_COS = 1e-9       # as the visible-normal sampler clamps cos θo


def ggx_distribution(cos_h: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """D(h) = α² / (π (cos²θh (α² − 1) + 1)²)."""
    a2 = alpha * alpha
    t = cos_h * cos_h * (a2 - 1.0) + 1.0
    return a2 / (math.pi * t * t)


def _lerp_index(x: np.ndarray):
    """Lower node, upper node and weight of x in [0, 1] on the table's nodes."""
    f = np.clip(x, 0.0, 1.0) * (TABLE_SIZE - 1)
    i = np.minimum(np.floor(f).astype(np.int64), TABLE_SIZE - 2)
    return i, i + 1, f - i


def albedo(cos_o: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """E(cos θo, r = √α), bilinear in the table."""
    r0, r1, wr = _lerp_index(np.sqrt(alpha))
    m0, m1, wm = _lerp_index(cos_o)
    low = ALBEDO[r0, m0] * (1 - wm) + ALBEDO[r0, m1] * wm
    high = ALBEDO[r1, m0] * (1 - wm) + ALBEDO[r1, m1] * wm
    return low * (1 - wr) + high * wr


def average_albedo(alpha: np.ndarray) -> np.ndarray:
    r0, r1, wr = _lerp_index(np.sqrt(alpha))
    return AVERAGE[r0] * (1 - wr) + AVERAGE[r1] * wr


def multiscatter_scale(cos_o: np.ndarray, alpha: np.ndarray, fss: np.ndarray) -> np.ndarray:
    """(K,3) factor of Multiscatter GGX on a single-scatter lobe; 1 where fss < 0 (the
    material is single-scatter GGX)."""
    E = albedo(cos_o, alpha)[:, None]
    E_avg = average_albedo(alpha)[:, None]
    f = np.clip(fss, 0.0, 1.0)
    fms = f * E_avg / (1.0 - f * (1.0 - E_avg))
    return np.where(fss < 0, 1.0, 1.0 + fms * (1.0 - E) / E)


def highlight(ns, wi, wo, alpha, constant, layer, eta, fss, fresnel) -> np.ndarray:
    """(K,3) BRDF of the rough lobe between wo and the light's direction wi, both above
    the shading normal ns: R(wo·h) · D · G2 / (4 cos θo cos θi), times the multiscatter
    factor."""
    cos_o = np.maximum(dot(wo, ns), SMALLEST_COS)
    cos_i = np.maximum(dot(wi, ns), SMALLEST_COS)
    h = normalize(wi + wo)
    cos_m = np.clip(dot(wo, h), 0.0, 1.0)
    D = ggx_distribution(np.clip(dot(ns, h), 0.0, 1.0), alpha)
    G2 = 1.0 / (1.0 + smith_lambda(cos_o, alpha) + smith_lambda(cos_i, alpha))
    R = constant + layer * fresnel(cos_m, eta)[:, None]
    lobe = (D * G2 / (4.0 * cos_o * cos_i))[:, None]
    return R * lobe * multiscatter_scale(cos_o, alpha, fss)


def mean_fresnel(eta: float, points: int = 256) -> float:
    """F_ss of a dielectric: 2 ∫ F(μ, η) μ dμ (midpoint rule)."""
    mu = (np.arange(points) + 0.5) / points
    return float(2.0 * np.mean(fresnel_dielectric(mu, np.full(points, float(eta))) * mu))
