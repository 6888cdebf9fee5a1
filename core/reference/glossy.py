"""Rough reflection and refraction as distribution ray tracing (Cook, Porter & Carpenter
1984): a rough surface sends `glossy_samples` stratified rays through a GGX lobe, the
microfacet distribution Cycles' Principled and Glossy BSDFs use (alpha = roughness²).

Each ray picks a microfacet normal m from the distribution of normals visible from the
viewer (Heitz 2018), so its weight is only Fresnel at m times Smith's height-correlated
shadowing over masking, G2 / G1(wo): no division by a pdf that could spike. The NumPy
reference lives here; core/kernels/glossy.py is the same math compiled.
"""
from __future__ import annotations

import math

import numpy as np

from ..arrays import channel_max
from ..optics import dot, normalize
from ..sampling import dimension_salt, stratified, uniform
from ..scene.lights import _orthonormal_basis

# Random dimensions of the lobe samples of a bounce at depth d: DIM_GLOSSY + 2d (+1),
# far above the light dimensions (core/sampling.py light_dimension).
DIM_GLOSSY = 1 << 30
# Sibling rays of one hit get keys of their own (bits 40-48), so that what they meet
# next does not draw the same random numbers: key ^ ((j + 1) << KEY_SHIFT).
KEY_SHIFT = 40


def glossy_dimension(depth: int, axis: int) -> int:
    return DIM_GLOSSY + 2 * int(depth) + axis


def glossy_salts(max_depth: int, seed: int) -> np.ndarray:
    """(max_depth + 1, 2) salts of the lobe dimensions, one row per depth (the kernels')."""
    return np.array([[dimension_salt(glossy_dimension(d, a), seed) for a in (0, 1)]
                     for d in range(max_depth + 1)], dtype=np.uint64)


def lobe_counts(beta_w: np.ndarray, rough: np.ndarray, glossy_samples: int) -> np.ndarray:
    """Rays per hit: N on a rough lobe that carries everything, fewer as its throughput
    β·w falls (at least one), one on a smooth one; the image stays unbiased either way."""
    scaled = np.ceil(glossy_samples * channel_max(beta_w)).astype(np.int64)
    return np.where(rough, np.clip(scaled, 1, glossy_samples), 1)


def child_keys(key: np.ndarray, j: np.ndarray) -> np.ndarray:
    return key ^ ((j.astype(np.uint64) + np.uint64(1)) << np.uint64(KEY_SHIFT))


def lobe_uniforms(key: np.ndarray, j: np.ndarray, count: np.ndarray, depth: np.ndarray,
                  seed: int):
    """Stratified (u1, u2) of sample j of `count` at each hit, jittered per child key."""
    u1, u2 = np.empty(len(key)), np.empty(len(key))
    for d in np.unique(depth):
        at = np.flatnonzero(depth == d)
        for n in np.unique(count[at]):
            sel = at[count[at] == n]
            u1[sel], u2[sel] = stratified(j[sel], int(n),
                                          uniform(key[sel], glossy_dimension(d, 0), seed),
                                          uniform(key[sel], glossy_dimension(d, 1), seed))
    return u1, u2


def sample_visible_normal(wo: np.ndarray, n: np.ndarray, alpha: np.ndarray,
                          u1: np.ndarray, u2: np.ndarray) -> np.ndarray:
    """World-space microfacet normals m, distributed as GGX normals visible from wo."""
    t, s = _orthonormal_basis(n)
    wx, wy = dot(wo, t), dot(wo, s)
    wz = np.maximum(dot(wo, n), 1e-9)
    vh = normalize(np.stack([alpha * wx, alpha * wy, wz], axis=1))
    lensq = vh[:, 0] ** 2 + vh[:, 1] ** 2
    inv = np.where(lensq > 0, 1.0 / np.sqrt(np.where(lensq > 0, lensq, 1.0)), 0.0)
    t1 = np.where(lensq[:, None] > 0,
                  np.stack([-vh[:, 1] * inv, vh[:, 0] * inv, np.zeros(len(vh))], axis=1),
                  np.array([1.0, 0.0, 0.0]))
    t2 = np.cross(vh, t1)
    r, phi = np.sqrt(u1), 2.0 * math.pi * u2
    p1, p2 = r * np.cos(phi), r * np.sin(phi)
    h = 0.5 * (1.0 + vh[:, 2])
    p2 = (1.0 - h) * np.sqrt(np.maximum(1.0 - p1 * p1, 0.0)) + h * p2
    p3 = np.sqrt(np.maximum(1.0 - p1 * p1 - p2 * p2, 0.0))
    nh = p1[:, None] * t1 + p2[:, None] * t2 + p3[:, None] * vh
    local = normalize(np.stack([alpha * nh[:, 0], alpha * nh[:, 1],
                                np.maximum(nh[:, 2], 1e-9)], axis=1))
    return local[:, 0:1] * t + local[:, 1:2] * s + local[:, 2:3] * n


def smith_lambda(cos: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """GGX's Λ(θ) = (√(1 + α² tan²θ) − 1) / 2."""
    c2 = np.maximum(cos * cos, 1e-24)
    return 0.5 * (np.sqrt(1.0 + alpha * alpha * (1.0 - c2) / c2) - 1.0)


def shadowing_over_masking(cos_o, cos_i, alpha) -> np.ndarray:
    """G2(wo, wi) / G1(wo), height-correlated: the weight of a visible-normal sample."""
    lo = smith_lambda(cos_o, alpha)
    return (1.0 + lo) / (1.0 + lo + smith_lambda(np.abs(cos_i), alpha))


def single_scatter_albedo(alpha: float, cos_o: float = 1.0, n: int = 256) -> float:
    """What a white single-scatter GGX lobe reflects of a uniform sky, ∫ D·G2 /(4 cos_o)
    dωi (midpoint rule, about 1e-3 accurate at n = 256): 1 minus what Multiscatter GGX
    gives back."""
    th = (np.arange(n) + 0.5) / n * (math.pi / 2)
    ph = (np.arange(2 * n) + 0.5) / (2 * n) * (2 * math.pi)
    T, P = np.meshgrid(th, ph, indexing="ij")
    wi = np.stack([np.sin(T) * np.cos(P), np.sin(T) * np.sin(P), np.cos(T)], -1)
    wo = np.array([math.sqrt(max(1 - cos_o ** 2, 0.0)), 0.0, cos_o])
    h = wi + wo
    h /= np.linalg.norm(h, axis=-1, keepdims=True)
    a2 = max(alpha, 1e-4) ** 2
    D = a2 / (math.pi * (h[..., 2] ** 2 * (a2 - 1) + 1) ** 2)
    lam_o = smith_lambda(np.array([cos_o]), np.array([alpha]))[0]
    G2 = 1.0 / (1.0 + lam_o + smith_lambda(wi[..., 2], np.full(wi.shape[:2], alpha)))
    f = D * G2 / (4 * cos_o)
    return float((f * np.sin(T)).sum() * (math.pi / 2 / n) * (math.pi / n))
