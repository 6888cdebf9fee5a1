"""The viewport's picture on screen: a float texture drawn through Blender's display-space
shader, so that its colour management is the one final renders get (no `bgl`; the `gpu`
module as it is in Blender 3.4, 4.x and 5.x)."""
from __future__ import annotations


class ViewportTexture:
    """The newest level as a GPUTexture, uploaded once per published version."""

    def __init__(self):
        self.texture = None
        self.version = -1

    def upload(self, frame, version: int) -> None:
        """Upload the frame's texture pixels (core.integrator.progressive.texture_pixels), which the
        render thread made: the viewport session submits every job with its opacity."""
        if version == self.version or frame is None:
            return
        import gpu
        height, width = frame.image.shape[:2]
        pixels = frame.display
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
