"""Error of a render against a reference, measured on what a viewer sees: sRGB values."""
from __future__ import annotations

import math

import numpy as np

ONE_STEP = 1.0 / 255.0      # one step of 8-bit colour


def display(image: np.ndarray) -> np.ndarray:
    """Linear RGB(A) → sRGB-encoded RGB in [0, 1], as a PNG of it would hold."""
    import core.scene.image
    return core.scene.image.linear_to_srgb(np.clip(image[..., :3], 0.0, 1.0))


def rmse(image: np.ndarray, reference: np.ndarray) -> float:
    return float(np.sqrt(np.mean((display(image) - display(reference)) ** 2)))


def errors(image: np.ndarray, reference: np.ndarray) -> dict:
    """RMSE, largest absolute error, PSNR (dB) and the share of pixels off by more than
    one 8-bit step in some channel, all after sRGB encoding."""
    diff = np.abs(display(image) - display(reference))
    err = float(np.sqrt(np.mean(diff ** 2)))
    return {"rmse": err, "max_abs": float(diff.max()),
            "psnr": math.inf if err == 0 else 20.0 * math.log10(1.0 / err),
            "off_share": float(np.mean(diff.max(axis=-1) > ONE_STEP))}


def pareto_front(points: list[tuple[float, float]]) -> list[int]:
    """Indices of the (time, error) points no other point beats on both, fastest first."""
    order = sorted(range(len(points)), key=lambda i: (points[i][0], points[i][1]))
    front, best = [], math.inf
    for i in order:
        if points[i][1] < best:
            front.append(i)
            best = points[i][1]
    return front
