"""Image files: sRGB-encoded PNG through Pillow, linear float32 as .npy, texture reading.

Textures are decoded by content, whose format the name's extension must agree with, and
only as PNG, JPEG, TIFF or OpenEXR (16-bit and float samples at their full value):
Pillow is asked for those formats alone, from bytes we read, so none of its other plugins
(EPS through Ghostscript, say) ever sees a file. Outputs are written to a temporary file
beside the target and renamed over it, so a failed write never leaves half an image.
"""
from __future__ import annotations

import errno
import io
import os
import secrets
import stat
import tempfile
import warnings
from pathlib import Path

import numpy as np

from .. import files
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
# zlib's level 1, as Blender writes PNGs by default (its 15 % compression): a 960x540
# render encoded in 25 ms against 71 ms at Pillow's default 6, for a file 14 % larger.
PNG_COMPRESS_LEVEL = 1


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
            stream, format="PNG", compress_level=PNG_COMPRESS_LEVEL)


def write_image(image: np.ndarray, path, *, alpha: bool = False) -> Path:
    """Write by extension: .png (sRGB, 8 bit; alpha only if asked) or .npy (linear float32),
    whole or not at all (write_atomically)."""
    suffix = output_type(path)
    return write_atomically(path, lambda stream: _encode(image, suffix, alpha, stream))


def write_atomically(path, encode) -> Path:
    """encode(stream) into a temporary file in the target's folder, renamed over the
    target once complete: the target is either the old file or the whole new one, never a
    part. A new file gets the mode any new file gets here (0666 less the umask); a file
    written over keeps its mode."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_beside(path)
    try:
        with os.fdopen(fd, "wb") as stream:
            encode(stream)
        _keep_mode(path, tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _create_beside(path: Path) -> tuple[int, Path]:
    """A new file beside `path`, created 0666 so that the umask applies as it does to any
    new file (tempfile.mkstemp's 0600 made every output private). The name is cut so
    that the temporary name fits where the target's does."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)
    stem = path.name[:200]
    for _ in range(100):
        tmp = path.with_name(f".{stem}.{secrets.token_hex(4)}.part")
        try:
            return os.open(tmp, flags, 0o666), tmp
        except FileExistsError:
            continue
    raise FileExistsError(errno.EEXIST, "no free temporary name", str(path.parent))


def _keep_mode(path: Path, tmp: Path) -> None:
    """A file written over keeps its permission bits: a 0644 image stays 0644."""
    try:
        st = os.stat(path)
    except OSError:
        return
    if stat.S_ISREG(st.st_mode):
        os.chmod(tmp, stat.S_IMODE(st.st_mode))


def rescue_image(image: np.ndarray, wanted) -> Path:
    """Save a finished image that could not go to `wanted`: linear .npy in the temp folder
    (0600 there, as the temp folder is shared)."""
    fd, tmp = tempfile.mkstemp(prefix=f"whitted-{Path(wanted).stem[:100]}-", suffix=".npy")
    with os.fdopen(fd, "wb") as stream:
        np.save(stream, image.astype(np.float32))
    return Path(tmp)


# -- textures --------------------------------------------------------------------------------
# What a texture file's name ends in, for each format: the name and the content must agree,
# so that a file is what it says it is (a .png holding NumPy data, or a JPEG, is refused).
EXTENSIONS = {"PNG": (".png",), "JPEG": (".jpg", ".jpeg", ".jpe", ".jfif"),
              "TIFF": (".tif", ".tiff"), "OpenEXR": (".exr",), "NumPy": (".npy",)}
# Pillow's 16-bit colour layouts, whose pixels it keeps to their high bytes; decoding the
# file a second time as the other byte order gives the low bytes (_pillow_16_bit).
WIDE_RAWMODES = ("RGB;16", "RGBA;16", "RGBX;16")
GREY_16_RAWMODES = ("I;16", "I;16B", "I;16L", "I;16R")
NATIVE = "L" if np.little_endian else "B"
_SAMPLE_TABLES: dict = {}


def texture_format(head: bytes) -> str | None:
    return next((name for sig, name in SIGNATURES if head.startswith(sig)), None)


def _read_bounded(path: Path) -> bytes:
    """The file's bytes, bounded by what is read, opened without blocking: a FIFO or a
    device is refused by what the opened file is, not by a stat before (or its st_size)."""
    try:
        return files.read_regular(path, MAX_TEXTURE_FILE_BYTES)
    except files.NotRegularFile as exc:
        if stat.S_ISDIR(exc.mode):      # as a missing file: a scene cannot probe the disk
            raise TextureUnusable(path) from None
        raise SceneError(f"image texture {str(path)!r}: is {files.file_kind(exc.mode)}, not "
                         f"an image file (reading it would block or never end); give the "
                         f"image file itself") from None
    except files.TooLarge:
        raise SceneError(f"image texture {str(path)!r}: larger than "
                         f"{MAX_TEXTURE_FILE_BYTES:,} bytes") from None
    except (OSError, ValueError):
        raise TextureUnusable(path) from None


def _check_name(path: Path, kind: str) -> None:
    """The name's extension must say what the content is."""
    if path.suffix.lower() in EXTENSIONS[kind]:
        return
    said = f"ends in {path.suffix!r}" if path.suffix else "has no extension"
    held = "a NumPy array" if kind == "NumPy" else f"a {kind} image"
    raise SceneError(f"image texture {str(path)!r}: the file holds {held} but its name "
                     f"{said}; rename it to end in {EXTENSIONS[kind][0]} (a texture's name "
                     f"and content must agree)")


def _unsupported(path: Path, what: str, fix: str) -> SceneError:
    return SceneError(f"image texture {str(path)!r}: {what} is not supported; {fix}")


def _check_pixels(path, width: int, height: int) -> None:
    if width * height > MAX_TEXTURE_PIXELS:
        raise SceneError(f"image texture {str(path)!r}: {width}x{height} = "
                         f"{width * height:,} pixels, more than the limit of "
                         f"{MAX_TEXTURE_PIXELS:,}; scale it down")


def _sample_table(top: int, srgb: bool) -> np.ndarray:
    """Every integer sample 0..top as linear float32: one table of 256 or 65,536 entries,
    not a float64 transfer curve over the whole image."""
    if (top, srgb) not in _SAMPLE_TABLES:
        x = np.arange(top + 1) / top
        _SAMPLE_TABLES[top, srgb] = (srgb_to_linear(x) if srgb else x).astype(np.float32)
    return _SAMPLE_TABLES[top, srgb]


def _to_linear(samples: np.ndarray, srgb: bool) -> np.ndarray:
    """Integer samples scaled to [0, 1], the sRGB curve undone if asked; floats as stored."""
    if samples.dtype.kind == "f":
        return samples.astype(np.float32)
    top = int(np.iinfo(samples.dtype).max)
    if samples.dtype.itemsize <= 2:
        return _sample_table(top, srgb)[samples]
    scaled = (samples / top).astype(np.float32)
    return srgb_to_linear(scaled).astype(np.float32) if srgb else scaled


def _tiff_layout(data: bytes) -> str | None:
    """'3 sample(s) of 32-bit floats' from a classic TIFF's first directory, or None: what
    a TIFF that Pillow cannot decode holds (RGB floats, float16, ...), to name it."""
    order = {b"II": "little", b"MM": "big"}.get(data[:2])

    def number(at: int, size: int) -> int:
        if at + size > len(data):
            raise IndexError(at)
        return int.from_bytes(data[at:at + size], order)

    try:
        first = number(4, 4)
        tags = {}
        for k in range(min(number(first, 2), 512)):
            entry = first + 2 + 12 * k
            tag, count = number(entry, 2), number(entry + 4, 4)
            if tag in (258, 277, 339) and number(entry + 2, 2) == 3:      # SHORT values
                tags[tag] = number(entry + 8 if count <= 2 else number(entry + 8, 4), 2)
    except (IndexError, TypeError):
        return None
    kinds = {1: "unsigned integers", 2: "signed integers", 3: "floats"}
    samples, bits = tags.get(277, 1), tags.get(258, 1)
    return f"{samples} sample(s) of {bits}-bit {kinds.get(tags.get(339, 1), 'data')}"


def _open_pillow(data: bytes, kind: str, path: Path):
    from PIL import Image, TiffImagePlugin  # noqa: F401  (TIFF registered: no init() of all)

    try:
        with warnings.catch_warnings():        # our own pixel limit is lower than Pillow's
            warnings.simplefilter("ignore", Image.DecompressionBombWarning)
            im = Image.open(io.BytesIO(data), formats=[kind])
    except Image.DecompressionBombError:
        raise SceneError(f"image texture {str(path)!r}: more pixels than the limit of "
                         f"{MAX_TEXTURE_PIXELS:,}; scale it down") from None
    except (OSError, ValueError, SyntaxError, EOFError):
        layout = _tiff_layout(data) if kind == "TIFF" else None
        if layout:
            raise _unsupported(path, f"a TIFF of {layout} per pixel",
                               "save it as OpenEXR (for floats), or as an 8- or 16-bit "
                               "TIFF") from None
        raise TextureUnusable(path) from None
    _check_pixels(path, *im.size)
    return im


def _pillow_array(im, path: Path) -> np.ndarray:
    try:
        return np.asarray(im)
    except (OSError, ValueError, SyntaxError, EOFError):
        raise TextureUnusable(path) from None


def _rawmode(im) -> str:
    """How the file stores its samples, as Pillow names it (e.g. 'RGB;16B'), N made B or L."""
    args = im.tile[0].args if im.tile else ""
    raw = args if isinstance(args, str) else (args[0] if args else "")
    return raw[:-1] + NATIVE if raw.endswith(";16N") else raw


def _pillow_16_bit(data: bytes, kind: str, path: Path, im, raw: str) -> np.ndarray:
    """16-bit RGB(A): Pillow keeps each sample's high byte; the same file decoded as the
    other byte order gives the low byte, and the two make the sample (0..65535)."""
    swapped = raw[:-1] + {"B": "L", "L": "B"}[raw[-1]]
    high = _pillow_array(im, path)
    with _open_pillow(data, kind, path) as other:
        other.tile = [t._replace(args=swapped if isinstance(t.args, str)
                                 else (swapped, *t.args[1:])) for t in other.tile]
        low = _pillow_array(other, path)
    return (high.astype(np.uint16) << 8) | low


def _pillow_samples(data: bytes, kind: str, path: Path, im) -> np.ndarray:
    """The samples as the file holds them: uint8, uint16 or uint32, or float32 (grey
    float TIFF), (H, W) or (H, W, C). Pillow's own conversions would cut 16-bit samples
    to 8 bits and clip floats to 0..255 (0x8080 came out 1.0 and a float 0.5 as 0)."""
    mode, raw = im.mode, _rawmode(im)
    if raw[:-1] in WIDE_RAWMODES and raw[-1] in "BL":
        return _pillow_16_bit(data, kind, path, im, raw)
    if raw in GREY_16_RAWMODES or mode.startswith("I;16"):
        grey = _pillow_array(im, path).astype(np.uint16)
        if kind == "TIFF" and im.tag_v2.get(262) == 0:     # WhiteIsZero, which Pillow keeps
            grey = np.uint16(65535) - grey
        return grey
    if ";16" in raw:
        raise _unsupported(path, f"a 16-bit {kind} laid out as {raw}",
                           "save it as 16-bit grey, RGB or RGBA, or as OpenEXR")
    if mode == "I":
        if raw.endswith("S"):
            raise _unsupported(path, f"a {kind} of signed whole-number samples ({raw})",
                               "save it with unsigned samples, or as OpenEXR")
        return _pillow_array(im, path).view(np.uint32)     # Pillow reads them as int32
    if mode == "F":
        return _pillow_array(im, path).astype(np.float32)
    try:
        return np.asarray(im.convert("RGB"))
    except (OSError, ValueError, SyntaxError, EOFError):
        raise TextureUnusable(path) from None


def _decode_pillow(data: bytes, kind: str, path: Path, colorspace: str) -> np.ndarray:
    with _open_pillow(data, kind, path) as im:
        samples = _pillow_samples(data, kind, path, im)
    px = _to_linear(samples, colorspace.lower() in ("srgb", "srgb_texture"))
    return px[..., None] if px.ndim == 2 else px


def _decode_exr(data: bytes, path: Path) -> np.ndarray:
    """OpenEXR through the Academy Software Foundation's bindings; pixels are linear. Each
    channel is read on its own (half and float may be mixed) and R, G, B or Y used."""
    try:
        import OpenEXR
    except ImportError:
        raise SceneError(f"image texture {str(path)!r}: OpenEXR textures need the OpenEXR "
                         f"package (requirements.txt)") from None

    try:
        (x0, y0), (x1, y1) = OpenEXR.File(io.BytesIO(data), header_only=True).header()[
            "dataWindow"]
    except (RuntimeError, OSError, ValueError, KeyError, TypeError):
        raise TextureUnusable(path) from None
    _check_pixels(path, int(x1) - int(x0) + 1, int(y1) - int(y0) + 1)
    try:
        channels = OpenEXR.File(io.BytesIO(data), separate_channels=True).channels()
    except (RuntimeError, OSError, ValueError):
        raise TextureUnusable(path) from None
    names = next((n for n in (("R", "G", "B"), ("Y",)) if all(c in channels for c in n)),
                 None)
    if names is None:
        raise _unsupported(path, f"an OpenEXR without R, G, B or Y channels (it has "
                                 f"{', '.join(sorted(channels)[:8]) or 'none'})",
                           "save the colour as R, G, B (or Y for grey)")
    planes = [np.asarray(channels[n].pixels) for n in names]
    whole = [n for n, p in zip(names, planes, strict=True) if p.dtype.kind != "f"]
    if whole:
        raise _unsupported(path, f"an OpenEXR whose {whole[0]} channel holds whole numbers "
                                 f"(UINT)", "save colour as half or float channels")
    return np.stack(planes, axis=-1).astype(np.float32)


def _decode_npy(data: bytes, path: Path) -> np.ndarray:
    """Linear float pixels (H, W, 1|3|4), as core/io/bundle.py writes them; the header is
    checked before any pixel is read, and nothing but floats becomes a pixel."""
    stream = io.BytesIO(data)
    fmt = np.lib.format
    try:
        version = fmt.read_magic(stream)
        read_header = fmt.read_array_header_1_0 if version == (1, 0) else fmt.read_array_header_2_0
        shape, _, dtype = read_header(stream)
    except (ValueError, OSError, EOFError):
        raise TextureUnusable(path) from None
    if len(shape) != 3 or shape[2] not in (1, 3, 4) or dtype.kind != "f":
        raise _unsupported(path, f"a .npy of {dtype} values shaped {tuple(shape)}",
                           "a .npy texture holds float pixels shaped (height, width, 1, 3 "
                           "or 4)")
    _check_pixels(path, shape[1], shape[0])
    stream.seek(0)
    try:
        return np.load(stream, allow_pickle=False).astype(np.float32)
    except (ValueError, OSError, EOFError):
        raise TextureUnusable(path) from None


def read_image(path, colorspace: str = "sRGB") -> np.ndarray:
    """Read a texture as float32 RGB(A) or grey, (H, W, C): the format is judged by the
    content and must agree with the name's extension. 8- and 16-bit (and 32-bit unsigned
    grey TIFF) samples are scaled to [0, 1], then decoded by `colorspace` ('sRGB' applies
    the sRGB curve, anything else reads them raw); float pixels (OpenEXR, float TIFF, .npy)
    are linear as stored, whatever colorspace says."""
    path = Path(path)
    data = _read_bounded(path)
    kind = texture_format(data[:8])
    if kind is None:
        raise TextureUnusable(path)
    _check_name(path, kind)
    if kind == "OpenEXR":
        return _decode_exr(data, path)
    if kind == "NumPy":
        return _decode_npy(data, path)
    return _decode_pillow(data, kind, path, colorspace)
