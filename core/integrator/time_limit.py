"""The render budget's time side: rays estimated before any is traced, held under a limit.

The estimate is made from the scene and the settings alone, in milliseconds (5 ms over
3M triangles: the effect plan's), so that a request that would run for days is refused
before its pilot or its BVH (a pilot of it would trace as long as the frame). It counts, per pixel:

- camera samples: `samples`, or `max_samples` where adaptive anti-aliasing may refine
  every pixel;
- shading points per camera sample: 1, plus √(max_depth) of the effect plan
  (core/wavefront/plan.py, which already cuts the depth where less provably suffices)
  per kind of branch a material spawns (reflection, refraction), plus `glossy_samples`
  where some surface is rough. The square root because few paths go deep: the bundled
  scenes trace 1.0 to 4.9 shading points per camera sample at depth 12 and 16 (glass
  stack the most), where this says 2 to 9, and the full depth said 33;
- shadow rays per shading point: for each light that delivers any light, `area_samples`
  if it has an extent (`world_samples` for the world), else 1; and `volume_steps` per
  lamp where some medium scatters. Throughput lowers the light samples of later bounces,
  which the estimate leaves out (an upper estimate again).

Seconds are the rays at the calibrated prices (core/integrator/prices.py: one for a
ray that hits and shades, one for a shadow ray with its light), on one thread. A limit
given (RenderSettings.time_limit, `--time-limit`) is wall time: the single-thread
seconds over the threads' calibrated speed-up. Without one, DEFAULT_CEILING refuses only
what is absurd: 8 hours on one thread, above every bundled scene, test and benchmark
(the largest, fog_glass.json at 3840x2160 with the Final preset, is estimated at 3.4 h,
at 1920x1080 0.85 h; a thousand area lights of 4,096 samples at 1920x1080, 29 days).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import SettingsError
from ..scene.emitters import scene_lights
from ..scene.world_light import WorldLight
from ..settings import RenderSettings
from ..wavefront.plan import make_plan
from .prices import Calibration, load_calibration

DEFAULT_CEILING = 8 * 3600.0       # single-thread seconds, where no time_limit is given
# What each knob is at in an ordinary render: the refusal names the knob furthest above
# its own, as the one to lower.
ORDINARY = {"resolution": 1920 * 1080, "samples": 16, "lights": 4, "light samples": 16,
            "max_depth": 9, "volume_steps": 8}
KNOB_NAMES = {"resolution": "the resolution (--width/--height)",
              "samples": "samples (--samples, or --max-samples with --adaptive)",
              "lights": "the number of lights",
              "light samples": "area_samples (--area-samples) or world_samples",
              "max_depth": "max_depth (--max-depth) or glossy_samples",
              "volume_steps": "volume_steps (--volume-steps)"}


@dataclass
class RayEstimate:
    pixels: int
    samples: int              # camera samples per pixel, the most adaptive may take
    shading_points: int       # per camera sample
    lights: int               # that deliver light
    light_samples: float      # shadow rays per light per shading point (their mean)
    volume_rays: int          # shadow rays per shading point for scattering media
    extended: int = 0         # of the lights, those with an extent (area, world, meshes)

    @property
    def camera_rays(self) -> int:
        return self.pixels * self.samples

    @property
    def hit_rays(self) -> int:
        """Rays that find a hit and shade it: camera, reflection, refraction, glossy."""
        return self.camera_rays * self.shading_points

    @property
    def shadow_rays(self) -> float:
        per_point = self.lights * self.light_samples + self.volume_rays
        return self.hit_rays * per_point

    @property
    def rays(self) -> float:
        return self.hit_rays + self.shadow_rays

    def seconds(self, calibration: Calibration) -> float:
        """Single-thread seconds at the calibrated prices."""
        prices = calibration.ray_seconds
        return self.hit_rays * prices["camera"] + self.shadow_rays * prices["shadow"]

    def dominant_knob(self, settings: RenderSettings) -> str:
        """The knob furthest above what an ordinary render uses: the one to lower."""
        depth = self.shading_points
        factors = {"resolution": self.pixels, "samples": self.samples,
                   "lights": self.lights, "light samples": self.light_samples,
                   "max_depth": depth, "volume_steps": settings.volume_steps
                   if self.volume_rays else 0}
        return max(factors, key=lambda k: factors[k] / ORDINARY[k])


def estimate_rays(scene, settings: RenderSettings, pixels: int) -> RayEstimate:
    """The rays a render of `pixels` pixels of `scene` with `settings` may trace (module
    docstring)."""
    plan = make_plan(scene, settings)
    lights = scene_lights(scene)
    samples = max(settings.samples, settings.max_samples if settings.adaptive_threshold > 0
                  else 0)
    branches = int(plan.reflection) + int(plan.refraction)
    glossy = settings.glossy_samples if any(m.is_glossy for m in scene.materials) else 0
    shading_points = 1 + math.ceil(math.sqrt(plan.max_depth)) * branches + glossy
    per_light = [_light_samples(lights[i], settings) for i in plan.lit_lights]
    volume_rays = settings.volume_steps * len(plan.scatter_lights) if plan.scattering else 0
    return RayEstimate(pixels=pixels, samples=samples, shading_points=shading_points,
                       lights=len(per_light),
                       light_samples=sum(per_light) / len(per_light) if per_light else 0.0,
                       volume_rays=volume_rays,
                       extended=sum(getattr(lights[i], "has_extent", False)
                                    for i in plan.lit_lights))


def _light_samples(light, settings: RenderSettings) -> int:
    if not getattr(light, "has_extent", False):
        return 1
    return settings.world_samples if isinstance(light, WorldLight) else settings.area_samples


def check_time(scene, settings: RenderSettings, pixels: int, *, tasks: int = 1,
               calibration: Calibration | None = None) -> RayEstimate:
    """Refuse, with SettingsError, a render whose estimated time is over the limit
    (`tasks` such renders' worth, for a frame split into that many tasks); the estimate."""
    calibration = calibration or load_calibration()
    est = estimate_rays(scene, settings, pixels)
    single = est.seconds(calibration)
    if settings.time_limit:
        threads = max(1, settings.thread_count)
        wall = single / calibration.speedup(threads)
        if wall > float(settings.time_limit) * tasks:
            raise SettingsError(_refusal(
                est, settings, f"{_duration(wall)} on {threads} thread(s)",
                _times(tasks, f"the time limit of {_duration(settings.time_limit)}"),
                "give a longer time limit (--time-limit, Time Limit in Blender)"))
    elif single > DEFAULT_CEILING * tasks:
        raise SettingsError(_refusal(
            est, settings, f"{_duration(single)} on one thread",
            _times(tasks, f"the default ceiling of {_duration(DEFAULT_CEILING)}"),
            "give a time limit to allow it (--time-limit SECONDS, RenderSettings.time_limit, "
            "Time Limit in Blender's Sampling panel)"))
    return est


def _refusal(est: RayEstimate, settings: RenderSettings, took: str, limit: str,
             override: str) -> str:
    knob = est.dominant_knob(settings)
    volume = f" and {est.volume_rays} in volumes" if est.volume_rays else ""
    per_point = est.lights * est.light_samples + est.volume_rays
    sampled = (f", {est.extended} of them sampled {settings.area_samples} times"
               if est.extended else "")
    return (f"render would trace about {_count(est.rays)} rays, estimated {took}, over "
            f"{limit}: {est.pixels:,} pixels x {est.samples} samples x "
            f"{est.shading_points} shading point(s), each with {per_point:,.0f} shadow "
            f"rays (from {est.lights} lights{sampled}{volume}); lower {KNOB_NAMES[knob]}, "
            f"or {override}")


def _times(tasks: int, limit: str) -> str:
    return limit if tasks == 1 else f"{tasks} tasks x {limit}"


def _count(n: float) -> str:
    if n < 1e6:
        return f"{n:,.0f}"
    exponent = int(math.floor(math.log10(n)))
    return f"{n / 10**exponent:.1f}e{exponent}"


def _duration(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.3g} s"
    if seconds < 2 * 3600:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.0f} days"
