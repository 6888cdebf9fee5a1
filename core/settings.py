"""Render settings: every quality knob, with its range checked."""
from __future__ import annotations

import os
from dataclasses import dataclass

from .checks import is_real, is_whole
from .errors import SettingsError
from .limits import (
    MAX_AREA_SAMPLES,
    MAX_CHUNK_SIZE,
    MAX_DEPTH,
    MAX_GLOSSY_SAMPLES,
    MAX_SAMPLES,
    MAX_SEED,
    MAX_TIME_SAMPLES,
    MAX_VOLUME_STEPS,
)
from .optics import FRESNEL_MODELS
from .sampling import LIGHT_SAMPLERS

TRANSMISSIVE_SHADOWS = ("opaque", "filtered")
MESH_LIGHT_PICKING = ("tree", "power")


@dataclass
class RenderSettings:
    samples: int = 4            # camera samples per pixel, stratified and jittered
    max_depth: int = 8          # reflection/refraction bounces after the camera ray
    threads: int = 0            # 0: one per core
    cutoff: float = 1e-3        # a branch whose throughput is below this is not traced
    area_samples: int = 16      # shadow rays per area (or soft) light per shading point
    # Where those samples lie: "sobol" (Owen-scrambled, shared across a pixel's samples)
    # or "jitter" (a jittered grid per shading point); docs/accuracy.md measures both.
    light_sampler: str = "sobol"
    # How a mesh light picks the triangle of each light sample: "tree", by its estimated
    # contribution at the shading point (core/scene/light_tree.py), or "power", by area ×
    # radiance alone (before issue 22); docs/accuracy.md measures both.
    mesh_light_picking: str = "tree"
    # Rays per rough reflection or refraction at what the camera sees; fewer where the
    # lobe's throughput is smaller, one on smooth surfaces (core/reference/glossy.py).
    glossy_samples: int = 16
    # Shadow rays per shading point towards the world, where the world is a light
    # (core/scene/world_light.py); fewer where the throughput is small, as area_samples.
    world_samples: int = 16
    # What clear objects cast: "opaque" shadows (Whitted 1980) or shadows "filtered" by
    # their transmission colour and Fresnel, unbent (POV-Ray); see core/reference/accel.py.
    transmissive_shadows: str = "filtered"
    seed: int = 0
    chunk_size: int = 65536     # rays per wavefront batch; bounds memory at any resolution
    fresnel: str = "exact"      # "exact" or "schlick"
    # 0: Wächter & Binder's ULP offsets (core/wavefront/spawn.py). > 0: the textbook fixed epsilon,
    # in scene units, kept to measure what the robust method buys (docs/robustness.md).
    offset_epsilon: float = 0.0
    # Adaptive anti-aliasing: pixels whose `samples` disagree by more than this (in [0, 1]
    # display units) or saw different objects get four times as many, and so on while
    # they still disagree, up to `max_samples` (core/wavefront/adaptive.py). 0: off.
    adaptive_threshold: float = 0.0
    max_samples: int = 16
    # Bytes the render may use at its peak (core/integrator/budget.py); 0: 75 % of physical memory.
    memory_limit: int = 0
    # Render to a target (core/integrator/target.py): the display-unit RMSE to reach, or
    # the seconds to fit, by choosing the samples after a pilot; 0: off.
    target_error: float = 0.0
    time_budget: float = 0.0
    # Wall seconds the render may take by its ray estimate, checked before any work
    # (core/integrator/time_limit.py); 0: refuse only the absurd (its DEFAULT_CEILING).
    time_limit: float = 0.0
    # Stratified distances along each ray segment inside a scattering medium, each with a
    # shadow ray per light (core/wavefront/inscatter.py); unused without one.
    volume_steps: int = 8
    # Instants of the shutter a scene with motion is rendered at, at most: the samples are
    # shared among min(time_samples, samples) time slices (core/scene/motion.py).
    time_samples: int = 16

    def validate(self) -> None:
        def whole(name, low, high=None):
            value = getattr(self, name)
            if not is_whole(value) or value < low or (high is not None and value > high):
                upper = f" and <= {high:,}" if high is not None else ""
                raise SettingsError(f"RenderSettings.{name} must be a whole number >= {low}"
                                    f"{upper}, got {value!r}")
        whole("samples", 1, MAX_SAMPLES)
        # A hard bound, not a quality choice: the integrator recurses once per bounce.
        whole("max_depth", 0, MAX_DEPTH)
        whole("threads", 0)
        whole("area_samples", 1, MAX_AREA_SAMPLES)
        whole("glossy_samples", 1, MAX_GLOSSY_SAMPLES)
        whole("world_samples", 1, MAX_AREA_SAMPLES)
        whole("seed", 0, MAX_SEED)
        whole("chunk_size", 1, MAX_CHUNK_SIZE)
        whole("max_samples", 1, MAX_SAMPLES)
        whole("volume_steps", 1, MAX_VOLUME_STEPS)
        whole("time_samples", 1, MAX_TIME_SAMPLES)
        whole("memory_limit", 0)
        for name in ("adaptive_threshold", "cutoff", "offset_epsilon", "target_error",
                     "time_budget", "time_limit"):
            if not is_real(getattr(self, name)):
                raise SettingsError(f"RenderSettings.{name} must be a number, got "
                                    f"{getattr(self, name)!r}")
        if not (0.0 <= float(self.adaptive_threshold) <= 1.0):
            raise SettingsError(f"RenderSettings.adaptive_threshold must be in [0, 1], got "
                                f"{self.adaptive_threshold!r}")
        if self.adaptive_threshold > 0 and self.max_samples <= self.samples:
            raise SettingsError(f"RenderSettings.max_samples ({self.max_samples}) must exceed "
                                f"samples ({self.samples}) when adaptive_threshold is on")
        if not (0.0 <= float(self.cutoff) < 1.0):
            raise SettingsError(f"RenderSettings.cutoff must be in [0, 1), got {self.cutoff!r}")
        if not (0.0 <= float(self.offset_epsilon) < float("inf")):
            raise SettingsError(f"RenderSettings.offset_epsilon must be >= 0 and finite, "
                                f"got {self.offset_epsilon!r}")
        if not (0.0 <= float(self.target_error) < 1.0):
            raise SettingsError(f"RenderSettings.target_error must be an RMSE in (0, 1) "
                                f"(0: off), got {self.target_error!r}")
        if not (0.0 <= float(self.time_budget) < float("inf")):
            raise SettingsError(f"RenderSettings.time_budget must be seconds > 0 and "
                                f"finite (0: off), got {self.time_budget!r}")
        if not (0.0 <= float(self.time_limit) < float("inf")):
            raise SettingsError(f"RenderSettings.time_limit must be seconds > 0 and "
                                f"finite (0: the default ceiling), got {self.time_limit!r}")
        if self.light_sampler not in LIGHT_SAMPLERS:
            raise SettingsError(f"RenderSettings.light_sampler must be one of "
                                f"{list(LIGHT_SAMPLERS)}, got {self.light_sampler!r}")
        if self.mesh_light_picking not in MESH_LIGHT_PICKING:
            raise SettingsError(f"RenderSettings.mesh_light_picking must be one of "
                                f"{list(MESH_LIGHT_PICKING)}, got {self.mesh_light_picking!r}")
        if self.transmissive_shadows not in TRANSMISSIVE_SHADOWS:
            raise SettingsError(f"RenderSettings.transmissive_shadows must be one of "
                                f"{list(TRANSMISSIVE_SHADOWS)}, got {self.transmissive_shadows!r}")
        if self.fresnel not in FRESNEL_MODELS:
            raise SettingsError(f"RenderSettings.fresnel must be one of "
                                f"{sorted(FRESNEL_MODELS)}, got {self.fresnel!r}")

    @property
    def thread_count(self) -> int:
        """Worker threads: as asked, but never more than the cores (more only cost memory)."""
        cores = os.cpu_count() or 1
        return min(self.threads, cores) if self.threads else cores
