"""Image files: sRGB-encoded PNG through Pillow, linear float32 as .npy, texture reading.

Textures are decoded by content, never by name, and only as PNG, JPEG, TIFF or OpenEXR:
Pillow is asked for those formats alone, from bytes we read, so none of its other plugins
(EPS through Ghostscript, say) ever sees a file. Outputs are written to a temporary file
beside the target and renamed over it, so a failed write never leaves half an image.
"""
from __future__ import annotations

import io
import os
import tempfile
import warnings
from pathlib import Path

import numpy as np

from ..errors import SceneError
from ..limits import MAX_TEXTURE_PIXELS

OUTPUT_TYPES = (".png", ".npy")
# Leading bytes of each format we decode: PNG, JPEG, TIFF (little/big endian, BigTIFF), EXR.
SIGNATURES = ((b"\x89PNG\r\n\x1a\n", "PNG"), (b"\xff\xd8\xff", "JPEG"),
              (b"II*\x00", "TIFF"), (b"MM\x00*", "TIFF"), (b"II+\x00", "TIFF"),
              (b"MM\x00+", "TIFF"), (b"v/1\x01", "OpenEXR"),
              # linear float pixels as core/io/bundle.py stores them (never pickles)
              (b"\x93NUMPY", "NumPy"))
MAX_TEXTURE_FILE_BYTES = 1 << 30


class TextureUnusable(SceneError):
    """A texture file is missing, unreadable or not an image we decode. One message for
    all of these, so that a scene cannot tell an absent file from a present one."""

    def __init__(self, path):
        super().__init__(f"image file {str(path)!r} cannot be used (missing, unreadable, or "
                         f"not a PNG, JPEG, TIFF or OpenEXR image)")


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


# -- writing ---------------------------------------------------------------------------------
def output_type(path) -> str:
    suffix = Path(path).suffix.lower()
    if suffix not in OUTPUT_TYPES:
        raise ValueError(f"{path}: unknown image type {suffix!r}; use .png or .npy")
    return suffix


def _encode(image: np.ndarray, suffix: str, alpha: bool, stream) -> None:
    from PIL import Image

    if suffix == ".npy":
        np.save(stream, image.astype(np.float32))
    else:
        data = to_png_bytes(image)
        Image.fromarray(data if alpha else np.ascontiguousarray(data[..., :3])).save(
            stream, format="PNG")


def write_image(image: np.ndarray, path, *, alpha: bool = False) -> Path:
    """Write by extension: .png (sRGB, 8 bit; alpha only if asked) or .npy (linear float32).

    The bytes go to a temporary file in the target's folder, renamed over the target once
    complete: the target is either the old file or the whole new image, never a part."""
    path = Path(path)
    suffix = output_type(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as stream:
            _encode(image, suffix, alpha, stream)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def rescue_image(image: np.ndarray, wanted) -> Path:
    """Save a finished image that could not go to `wanted`: linear .npy in the temp folder."""
    fd, tmp = tempfile.mkstemp(prefix=f"whitted-{Path(wanted).stem}-", suffix=".npy")
    with os.fdopen(fd, "wb") as stream:
        np.save(stream, image.astype(np.float32))
    return Path(tmp)


def check_writable(path) -> None:
    """Raise ValueError unless `path` can take an image: a known type, not a folder, and a
    folder (or the nearest folder that exists above it) where we may create files."""
    path = Path(path)
    if path.is_dir():
        raise ValueError(f"{path}: is a folder; give a file name ending in .png or .npy")
    output_type(path)
    folder = path.parent
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir():
        raise ValueError(f"{path}: {folder} is not a folder")
    try:
        fd, probe = tempfile.mkstemp(prefix=".whitted-probe-", dir=folder)
    except OSError as exc:
        raise ValueError(f"{path}: cannot write in {folder} ({exc.strerror})") from None
    os.close(fd)
    os.unlink(probe)


# -- textures --------------------------------------------------------------------------------
def texture_format(head: bytes) -> str | None:
    return next((name for sig, name in SIGNATURES if head.startswith(sig)), None)


def _read_bounded(path: Path) -> bytes:
    try:
        with open(path, "rb") as f:
            data = f.read(MAX_TEXTURE_FILE_BYTES + 1)
    except OSError:
        raise TextureUnusable(path) from None
    if len(data) > MAX_TEXTURE_FILE_BYTES:
        raise SceneError(f"image texture {path}: larger than {MAX_TEXTURE_FILE_BYTES:,} bytes")
    return data


def _check_pixels(path, width: int, height: int) -> None:
    if width * height > MAX_TEXTURE_PIXELS:
        raise SceneError(f"image texture {path}: {width}x{height} = {width * height:,} pixels, "
                         f"more than the limit of {MAX_TEXTURE_PIXELS:,}; scale it down")


def _srgb_table() -> np.ndarray:
    return srgb_to_linear(np.arange(256) / 255.0).astype(np.float32)


def _decode_pillow(data: bytes, kind: str, path: Path, colorspace: str) -> np.ndarray:
    from PIL import Image, TiffImagePlugin  # noqa: F401  (TIFF registered: no init() of all)

    try:
        with warnings.catch_warnings():        # our own pixel limit is lower than Pillow's
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(io.BytesIO(data), formats=[kind])
    except Image.DecompressionBombError:
        raise SceneError(f"image texture {path}: more pixels than the limit of "
                         f"{MAX_TEXTURE_PIXELS:,}; scale it down") from None
    except (OSError, ValueError, SyntaxError, EOFError):
        raise TextureUnusable(path) from None
    with im:
        _check_pixels(path, *im.size)
        try:
            rgb = np.asarray(im.convert("RGB"))
        except (OSError, ValueError, SyntaxError, EOFError):
            raise TextureUnusable(path) from None
    # A table of 256 entries, not a float64 transfer curve over the whole image.
    if colorspace.lower() in ("srgb", "srgb_texture"):
        return _srgb_table()[rgb]
    return rgb.astype(np.float32) * np.float32(1 / 255)


def _decode_exr(data: bytes, path: Path) -> np.ndarray:
    """OpenEXR through the Academy Software Foundation's bindings; pixels are linear."""
    try:
        import OpenEXR
    except ImportError:
        raise SceneError(f"image texture {path}: OpenEXR textures need the OpenEXR package "
                         f"(requirements.txt)") from None

    try:
        (x0, y0), (x1, y1) = OpenEXR.File(io.BytesIO(data), header_only=True).header()[
            "dataWindow"]
    except (RuntimeError, OSError, ValueError, KeyError, TypeError):
        raise TextureUnusable(path) from None
    _check_pixels(path, int(x1) - int(x0) + 1, int(y1) - int(y0) + 1)
    try:
        channels = OpenEXR.File(io.BytesIO(data)).channels()
    except (RuntimeError, OSError, ValueError):
        raise TextureUnusable(path) from None
    for name in ("RGBA", "RGB", "Y"):
        if name in channels:
            px = np.asarray(channels[name].pixels, dtype=np.float32)
            return px[..., None] if px.ndim == 2 else px
    raise TextureUnusable(path)


def _decode_npy(data: bytes, path: Path) -> np.ndarray:
    stream = io.BytesIO(data)
    fmt = np.lib.format
    try:
        version = fmt.read_magic(stream)
        read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
        shape = read_header(stream)[0]
    except (ValueError, OSError, EOFError):
        raise TextureUnusable(path) from None
    if len(shape) != 3:
        raise TextureUnusable(path)
    _check_pixels(path, shape[1], shape[0])
    stream.seek(0)
    try:
        return np.load(stream, allow_pickle=False).astype(np.float32)
    except (ValueError, OSError, EOFError):
        raise TextureUnusable(path) from None


def read_image(path, colorspace: str = "sRGB") -> np.ndarray:
    """Read a texture as linear float32 RGB(A): colorspace 'sRGB' decodes 8-bit images,
    anything else reads them raw; OpenEXR pixels are linear already."""
    path = Path(path)
    data = _read_bounded(path)
    kind = texture_format(data[:8])
    if kind is None:
        raise TextureUnusable(path)
    if kind == "OpenEXR":
        return _decode_exr(data, path)
    if kind == "NumPy":
        return _decode_npy(data, path)
    return _decode_pillow(data, kind, path, colorspace)
