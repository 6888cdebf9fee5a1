"""The viewport's picture on screen: a float texture drawn through Blender's display-space
shader, so that its colour management is the one final renders get (no `bgl`; the `gpu`
module as it is in Blender 3.4, 4.x and 5.x)."""
from __future__ import annotations

import numpy as np

# Largest finite half float is 65504: brighter values would turn into Inf in RGBA16F.
HALF_MAX = 65000.0


def texture_pixels(image: np.ndarray, opaque: bool) -> np.ndarray:
    """Core image (row 0 at the top) → flat float32 RGBA, row 0 at the bottom (GL's),
    finite and below half-float overflow."""
    pixels = np.nan_to_num(image[::-1], nan=0.0, posinf=HALF_MAX, neginf=0.0)
    pixels = np.clip(pixels, 0.0, HALF_MAX).astype(np.float32)
    if opaque:
        pixels[..., 3] = 1.0
    return np.ascontiguousarray(pixels).reshape(-1)


class ViewportTexture:
    """The newest level as a GPUTexture, uploaded once per published version."""

    def __init__(self):
        self.texture = None
        self.version = -1

    def upload(self, frame, version: int, opaque: bool) -> None:
        if version == self.version or frame is None:
            return
        import gpu
        height, width = frame.image.shape[:2]
        pixels = texture_pixels(frame.image, opaque)
        buffer = gpu.types.Buffer("FLOAT", pixels.size, pixels)
        self.texture = gpu.types.GPUTexture((width, height), format="RGBA16F", data=buffer)
        self.version = version

    def draw(self, engine, scene, width: int, height: int) -> bool:
        """Stretch the texture over the region; False while there is nothing to draw."""
        if self.texture is None:
            return False
        import gpu
        from gpu_extras.presets import draw_texture_2d
        gpu.state.blend_set("ALPHA_PREMULT")
        engine.bind_display_space_shader(scene)
        draw_texture_2d(self.texture, (0, 0), width, height)
        engine.unbind_display_space_shader()
        gpu.state.blend_set("NONE")
        return True
