"""scene.whitted: the quality knobs, with the defaults and ranges of core.RenderSettings."""
from __future__ import annotations

import math

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty

from ..core import RenderSettings
from ..core.integrator.presets import PRESETS, preset_costs

_DEFAULTS = RenderSettings()
_PRESET_TEXT = {"draft": "1 sample, 3 bounces: for placing objects and lights",
                "preview": "4 samples, 12 bounces",
                "final": "16 samples, 16 bounces"}


def _preset_items():
    costs = preset_costs()
    items = [("CUSTOM", "Custom", "The knobs below, as set", 0)]
    for i, name in enumerate(PRESETS, start=1):
        cost = (f" Measured: {costs[name]:.2g}x Final's render time (docs/accuracy.md)"
                if name in costs else "")
        items.append((name.upper(), name.title(), f"{_PRESET_TEXT[name]}.{cost}", i))
    return items


def _matches(settings, values: dict) -> bool:
    return all(math.isclose(getattr(settings, k), v, rel_tol=1e-5, abs_tol=1e-9)
               for k, v in values.items())


def _get_preset(settings) -> int:
    """The preset the knobs equal now (0, Custom, once any knob is changed by hand)."""
    for i, values in enumerate(PRESETS.values(), start=1):
        if _matches(settings, values):
            return i
    return 0


def _set_preset(settings, index: int) -> None:
    if index > 0:
        for key, value in list(PRESETS.values())[index - 1].items():
            setattr(settings, key, value)


class WhittedSceneSettings(bpy.types.PropertyGroup):
    preset: EnumProperty(
        name="Preset", items=_preset_items(), get=_get_preset, set=_set_preset,
        description="Quality preset chosen from the accuracy/time study: sets the knobs "
                    "below")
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
    glossy_samples: IntProperty(
        name="Glossy Samples", default=_DEFAULTS.glossy_samples, min=1, max=256,
        soft_max=64,
        description="Rays per rough reflection or refraction that the camera sees; fewer "
                    "where the lobe carries less light, one on smooth surfaces")
    world_samples: IntProperty(
        name="World Samples", default=_DEFAULTS.world_samples, min=1, max=1024,
        soft_max=64,
        description="Shadow rays towards the world (its colour, environment or sky) per "
                    "shading point; fewer where the path carries less light")
    volume_steps: IntProperty(
        name="Volume Steps", default=_DEFAULTS.volume_steps, min=1, max=1024, soft_max=64,
        description="Distances marched along each ray segment inside a scattering volume, "
                    "with a shadow ray per light at each (only scenes with a scattering "
                    "volume trace them)")
    time_samples: IntProperty(
        name="Time Samples", default=_DEFAULTS.time_samples, min=1, max=1024, soft_max=64,
        description="Instants of the shutter that Motion Blur renders, at most (never more "
                    "than the samples, which they share): each is a render of its own, "
                    "with its BVH built again")
    transmissive_shadows: EnumProperty(
        name="Glass Shadows", default=_DEFAULTS.transmissive_shadows.upper(),
        items=[("FILTERED", "Filtered",
                "Glass and water let light through, tinted by their transmission colour "
                "and dimmed by Fresnel, unbent (as POV-Ray does)", 0),
               ("OPAQUE", "Opaque",
                "Glass and water cast shadows as solid objects do (as Whitted 1980)", 1)],
        description="What transmissive objects cast")
    light_sampler: EnumProperty(
        name="Light Sampler", default=_DEFAULTS.light_sampler.upper(),
        items=[("SOBOL", "Sobol", "Owen-scrambled Sobol points shared by all of a pixel's "
                "samples: less grain in soft shadows at the same cost (docs/light-sampling.md)",
                0),
               ("JITTER", "Jittered Grid", "A jittered grid per shading point, as before", 1)],
        description="Where the shadow rays of area, mesh and soft lights go")

    adaptive_threshold: FloatProperty(
        name="Adaptive Threshold", default=_DEFAULTS.adaptive_threshold, min=0.0, max=1.0,
        soft_max=0.2, precision=3, step=0.1,
        description="Pixels whose samples differ by more than this, or that see different "
                    "objects or a sub-pixel object, get four times the samples, again while "
                    "they still differ, up to Max Samples. 0 turns it off")
    max_samples: IntProperty(
        name="Max Samples", default=_DEFAULTS.max_samples, min=2, max=4096, soft_max=256,
        description="Samples per pixel where adaptive anti-aliasing refines")
    viewport_samples: IntProperty(
        name="Viewport Samples", default=16, min=1, max=4096, soft_max=64,
        description="Rendered shading refines up to this many samples per pixel (adaptive "
                    "anti-aliasing after the full-resolution one-sample picture); 1 stops "
                    "at that picture")
    viewport_start_divider: IntProperty(
        name="Start Resolution", default=8, min=1, max=64, soft_max=16,
        description="After a change Rendered shading first shows 1/N of the resolution, "
                    "then halves N until the full resolution")
    target_error: FloatProperty(
        name="Target Error", default=0.0, min=0.0, max=0.5, soft_max=0.1, precision=4,
        step=0.1, description="Render to this RMSE (display units; 0: off): a pilot "
                              "predicts the samples it needs, and passes refine until the "
                              "picture's own error estimate reaches it")
    time_budget: FloatProperty(
        name="Time Budget", default=0.0, min=0.0, soft_max=600.0, precision=1,
        unit="TIME_ABSOLUTE",
        description="Render with as many samples as fit in this many seconds (0: off)")
    time_limit: FloatProperty(
        name="Time Limit", default=0.0, min=0.0, soft_max=3600.0, precision=0,
        unit="TIME_ABSOLUTE",
        description="Refuse, before tracing, a render whose estimated rays take longer "
                    "than this (0: refuse only what would take over 8 hours on one thread)")
    effect_passes: BoolProperty(
        name="Effect Passes", default=False,
        description="Write the Whitted Direct, Reflection and Refraction passes (summing to "
                    "Combined), Whitted Rays (rays traced per pixel) and Whitted Error (each "
                    "pixel's estimated standard error, display units)")

    def render_settings(self, threads: int, chunk_size: int,
                        targets: bool = False) -> RenderSettings:
        """The knobs as core settings; the target error and time budget only with
        `targets` (the final render: the viewport refines by its own levels)."""
        adaptive = self.adaptive_threshold > 0 and self.max_samples > self.samples
        return RenderSettings(samples=self.samples, max_depth=self.max_depth,
                              cutoff=self.cutoff, area_samples=self.area_samples,
                              glossy_samples=self.glossy_samples,
                              world_samples=self.world_samples,
                              volume_steps=self.volume_steps,
                              time_samples=self.time_samples,
                              transmissive_shadows=self.transmissive_shadows.lower(),
                              light_sampler=self.light_sampler.lower(),
                              threads=threads, chunk_size=chunk_size,
                              adaptive_threshold=self.adaptive_threshold if adaptive else 0.0,
                              max_samples=self.max_samples,
                              target_error=self.target_error if targets else 0.0,
                              time_budget=self.time_budget if targets else 0.0,
                              time_limit=self.time_limit)


def register() -> None:
    bpy.utils.register_class(WhittedSceneSettings)
    bpy.types.Scene.whitted = PointerProperty(type=WhittedSceneSettings)


def unregister() -> None:
    del bpy.types.Scene.whitted
    bpy.utils.unregister_class(WhittedSceneSettings)
