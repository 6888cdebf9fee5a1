"""scene.whitted: the quality knobs, with the defaults and ranges of core.RenderSettings."""
from __future__ import annotations

import bpy
from bpy.props import FloatProperty, IntProperty, PointerProperty

from ..core import RenderSettings

_DEFAULTS = RenderSettings()


class WhittedSceneSettings(bpy.types.PropertyGroup):
    samples: IntProperty(
        name="Samples", default=_DEFAULTS.samples, min=1, max=4096, soft_max=64,
        description="Camera rays per pixel, stratified and jittered (anti-aliasing)")
    max_depth: IntProperty(
        name="Max Depth", default=_DEFAULTS.max_depth, min=0, max=64, soft_max=16,
        description="Mirror and glass bounces after the camera ray")
    cutoff: FloatProperty(
        name="Throughput Cutoff", default=_DEFAULTS.cutoff, min=0.0, max=0.999,
        soft_max=0.1, precision=4, step=0.01,
        description="A reflection or refraction branch whose weight falls below this is "
                    "not traced")
    area_samples: IntProperty(
        name="Area Light Samples", default=_DEFAULTS.area_samples, min=1, max=1024,
        soft_max=64,
        description="Shadow rays per area light (or soft point and spot light) per "
                    "shading point")

    def render_settings(self, threads: int) -> RenderSettings:
        return RenderSettings(samples=self.samples, max_depth=self.max_depth,
                              cutoff=self.cutoff, area_samples=self.area_samples,
                              threads=threads)


def register() -> None:
    bpy.utils.register_class(WhittedSceneSettings)
    bpy.types.Scene.whitted = PointerProperty(type=WhittedSceneSettings)


def unregister() -> None:
    del bpy.types.Scene.whitted
    bpy.utils.unregister_class(WhittedSceneSettings)
