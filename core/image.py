"""Image files: sRGB-encoded PNG through Pillow, linear float32 as .npy, texture reading."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .errors import SceneError


def linear_to_srgb(x: np.ndarray) -> np.ndarray:
    """The sRGB transfer function (IEC 61966-2-1) on values clipped to [0, 1]."""
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055)


def srgb_to_linear(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return np.where(x <= 0.04045, x / 12.92, np.power((x + 0.055) / 1.055, 2.4))


def to_png_bytes(image: np.ndarray) -> np.ndarray:
    """Linear RGBA float → 8-bit sRGB RGBA (alpha stays linear, as in PNG)."""
    rgb = np.round(linear_to_srgb(image[..., :3]) * 255.0)
    a = np.round(np.clip(image[..., 3:4], 0.0, 1.0) * 255.0)
    return np.concatenate([rgb, a], axis=-1).astype(np.uint8)


def write_image(image: np.ndarray, path, *, alpha: bool = False) -> Path:
    """Write by extension: .png (sRGB, 8 bit; alpha only if asked) or .npy (linear float32)."""
    from PIL import Image

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    suffix = path.suffix.lower()
    if suffix == ".npy":
        np.save(path, image.astype(np.float32))
    elif suffix == ".png":
        data = to_png_bytes(image)
        Image.fromarray(data if alpha else np.ascontiguousarray(data[..., :3])).save(path)
    else:
        raise ValueError(f"{path}: unknown image type {suffix!r}; use .png or .npy")
    return path


def read_image(path, colorspace: str = "sRGB") -> np.ndarray:
    """Read a texture as linear float32 RGB; colorspace 'sRGB' decodes, anything else is raw."""
    from PIL import Image

    path = Path(path)
    if path.suffix.lower() == ".npy":
        return np.load(path).astype(np.float32)
    try:
        with Image.open(path) as im:
            data = np.asarray(im.convert("RGB"), dtype=np.float32) / 255.0
    except (OSError, ValueError) as exc:
        raise SceneError(f"image texture {path}: cannot be read ({exc})") from None
    if colorspace.lower() in ("srgb", "srgb_texture"):
        data = srgb_to_linear(data)
    return data.astype(np.float32)
