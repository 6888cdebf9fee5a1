"""The X server's screen as a PPM file, read with Xlib's XGetImage through ctypes.

The window test takes its screenshots this way instead of with bpy.ops.screen.screenshot.
An operator run from a script needs a context override, and while the override is active,
Blender 3.4 looks up context members in its Python dict without taking the GIL whenever
another thread holds it (BPY_context_member_get trusts PyC_IsInterpreterActive, which is
true for any thread). Whitted's render threads hold the GIL between their compiled
kernels, so such an operator crashed Blender (gdb: _PyErr_Fetch in PyDict_GetItemString
on the main thread while two render-pool threads held and waited for the GIL). XGetImage
reads what Xvfb shows and needs neither an operator nor the GIL.
"""
from __future__ import annotations

import ctypes
from pathlib import Path

import numpy as np

Z_PIXMAP = 2
ALL_PLANES = ctypes.c_ulong(~0 & 0xFFFFFFFFFFFFFFFF)


class XImage(ctypes.Structure):
    # The leading fields of Xlib's struct _XImage, as far as the pixel masks.
    _fields_ = [("width", ctypes.c_int), ("height", ctypes.c_int),
                ("xoffset", ctypes.c_int), ("format", ctypes.c_int),
                ("data", ctypes.POINTER(ctypes.c_ubyte)),
                ("byte_order", ctypes.c_int), ("bitmap_unit", ctypes.c_int),
                ("bitmap_bit_order", ctypes.c_int), ("bitmap_pad", ctypes.c_int),
                ("depth", ctypes.c_int), ("bytes_per_line", ctypes.c_int),
                ("bits_per_pixel", ctypes.c_int), ("red_mask", ctypes.c_ulong),
                ("green_mask", ctypes.c_ulong), ("blue_mask", ctypes.c_ulong)]


def _xlib():
    lib = ctypes.CDLL("libX11.so.6")
    lib.XOpenDisplay.restype = ctypes.c_void_p
    lib.XOpenDisplay.argtypes = [ctypes.c_char_p]
    lib.XDefaultRootWindow.restype = ctypes.c_ulong
    lib.XDefaultRootWindow.argtypes = [ctypes.c_void_p]
    lib.XGetImage.restype = ctypes.POINTER(XImage)
    lib.XGetImage.argtypes = [ctypes.c_void_p, ctypes.c_ulong, ctypes.c_int, ctypes.c_int,
                              ctypes.c_uint, ctypes.c_uint, ctypes.c_ulong, ctypes.c_int]
    for name in ("XDisplayWidth", "XDisplayHeight"):
        getattr(lib, name).argtypes = [ctypes.c_void_p, ctypes.c_int]
    lib.XFree.argtypes = [ctypes.c_void_p]
    lib.XCloseDisplay.argtypes = [ctypes.c_void_p]
    return lib


def screen_rgb() -> np.ndarray:
    """The whole default screen, row 0 at the top (X's y grows downwards), as (h, w, 3)
    uint8."""
    lib = _xlib()
    display = lib.XOpenDisplay(None)
    if not display:
        raise RuntimeError("cannot open the X display (is DISPLAY set?)")
    try:
        width, height = lib.XDisplayWidth(display, 0), lib.XDisplayHeight(display, 0)
        image = lib.XGetImage(display, lib.XDefaultRootWindow(display), 0, 0, width, height,
                              ALL_PLANES, Z_PIXMAP)
        if not image:
            raise RuntimeError(f"XGetImage failed for {width}x{height}")
        try:
            return _as_rgb(image.contents)
        finally:
            lib.XFree(ctypes.cast(image.contents.data, ctypes.c_void_p))
            lib.XFree(image)
    finally:
        lib.XCloseDisplay(display)


def _as_rgb(image: XImage) -> np.ndarray:
    if image.bits_per_pixel != 32 or image.byte_order != 0:
        raise RuntimeError(f"unexpected X image layout: {image.bits_per_pixel} bits a "
                           f"pixel, byte order {image.byte_order}")
    rows = np.ctypeslib.as_array(image.data, shape=(image.height * image.bytes_per_line,))
    pixels = rows.reshape(image.height, image.bytes_per_line)[:, :image.width * 4]
    words = pixels.copy().view("<u4").reshape(image.height, image.width)
    channels = [(words & mask) >> (int(mask).bit_length() - 8)
                for mask in (image.red_mask, image.green_mask, image.blue_mask)]
    return np.stack(channels, axis=-1).astype(np.uint8)


def window_rgb(x: int, y: int, width: int, height: int) -> np.ndarray:
    """A Blender window's pixels: (x, y) is its bottom-left corner as Blender gives it
    (Window.x, Window.y: y counted from the screen's bottom)."""
    screen = screen_rgb()
    top = screen.shape[0] - y - height
    if x < 0 or top < 0 or x + width > screen.shape[1] or top + height > screen.shape[0]:
        raise RuntimeError(f"the window ({width}x{height} at {x}, {y}) is not all on the "
                           f"{screen.shape[1]}x{screen.shape[0]} screen")
    return screen[top:top + height, x:x + width]


def save_ppm(rgb: np.ndarray, path: Path) -> None:
    height, width, _ = rgb.shape
    path.write_bytes(f"P6 {width} {height} 255\n".encode() + rgb.tobytes())
