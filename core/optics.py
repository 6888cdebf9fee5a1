"""Mirror reflection, Snell refraction and dielectric Fresnel, on batches of unit vectors.

Conventions: d is the incoming direction, n a unit normal on the side d comes from
(dot(d, n) < 0), eta = n_transmitted / n_incident.
"""
from __future__ import annotations

import numpy as np


def dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.einsum("ij,ij->i", a, b)


def normalize(v: np.ndarray) -> np.ndarray:
    length = np.sqrt(dot(v, v))
    return v / np.where(length > 0, length, 1.0)[:, None]


def reflect(d: np.ndarray, n: np.ndarray) -> np.ndarray:
    """R = I − 2 (N·I) N."""
    return d - 2.0 * dot(d, n)[:, None] * n


def cos_transmitted(cos_i: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """cos θt by Snell's law; NaN-free: 0 where total internal reflection happens."""
    sin2_t = (1.0 - cos_i * cos_i) / (eta * eta)
    return np.sqrt(np.maximum(1.0 - sin2_t, 0.0))


def total_internal_reflection(cos_i: np.ndarray, eta: np.ndarray) -> np.ndarray:
    return (1.0 - cos_i * cos_i) > eta * eta


def refract(d: np.ndarray, n: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """T = I/η + (cos θi/η − cos θt) N; meaningless where total internal reflection holds."""
    cos_i = -dot(d, n)
    cos_t = cos_transmitted(cos_i, eta)
    t = d / eta[:, None] + (cos_i / eta - cos_t)[:, None] * n
    return normalize(t)


def fresnel_dielectric(cos_i: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Exact unpolarised reflectance ½(r_s² + r_p²); 1 under total internal reflection."""
    cos_i = np.clip(cos_i, 0.0, 1.0)
    cos_t = cos_transmitted(cos_i, eta)
    with np.errstate(divide="ignore", invalid="ignore"):
        r_s = (cos_i - eta * cos_t) / (cos_i + eta * cos_t)
        r_p = (eta * cos_i - cos_t) / (eta * cos_i + cos_t)
        f = 0.5 * (r_s * r_s + r_p * r_p)
    f = np.where(total_internal_reflection(cos_i, eta), 1.0, np.nan_to_num(f, nan=1.0))
    return np.where(eta == 1.0, 0.0, f)     # no interface, even at grazing incidence


def fresnel_schlick(cos_i: np.ndarray, eta: np.ndarray) -> np.ndarray:
    """Schlick's approximation, using the angle on the denser side; 1 under TIR."""
    r0 = ((eta - 1.0) / (eta + 1.0)) ** 2
    cos = np.where(eta < 1.0, cos_transmitted(np.clip(cos_i, 0, 1), eta), np.clip(cos_i, 0, 1))
    f = r0 + (1.0 - r0) * (1.0 - cos) ** 5
    return np.where(total_internal_reflection(np.clip(cos_i, 0, 1), eta), 1.0, f)


FRESNEL_MODELS = {"exact": fresnel_dielectric, "schlick": fresnel_schlick}
