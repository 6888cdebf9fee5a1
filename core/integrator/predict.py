"""core.predict: a render's time and error, told before it runs, from a pilot of it.

The pilot traces a few bands of the frame's rows, spread over it from top to bottom, at
the frame's own resolution and with the render's own knobs (core/integrator/pilot.py).
Each band is an ordinary core.render, so it counts the rays of every kind a pixel of this
scene costs, and its error pass (core/wavefront/error.py) measures how much a pixel's
samples spread. From them:

- rays of each kind = the pilot's per camera sample × the frame's camera samples (its
  pixels × samples, and the pilot's share of refined pixels with their extra samples);
- seconds = the BVH build the pilot timed (the first band builds the whole scene's;
  nothing where the render is handed the pilot's BVH, as the CLI and targets do)
  + a render's fixed cost (the later bands' median), both once per time slice of a scene
  that moves (core/integrator/shutter.py: each slice builds its BVH again, unless only
  the camera moves)
  + the render's batches × what a batch's Python costs besides its rays (the pilot times
  it; it holds the GIL, so it is counted once whatever the threads)
  + Σ rays of a kind × its cost on this machine (core/integrator/calibration.py), scaled
  by this scene's own cost against that sum in the pilot (its shaders and BVH may be
  dearer than the calibration scenes'), divided by what the cores give the render's
  threads now (core/integrator/cores.py; the calibrated speed-up where not measured);
- RMSE = the pilot's mean squared standard error per pixel, scaled from its samples to the
  render's: the expected display-unit RMSE from the converged image *of these knobs*.
  What the knobs leave out (depth, cutoff, light samples against a reference's) is bias,
  which the accuracy study prices instead (docs/accuracy.md).

The pilot costs about 49k camera samples and is held to 5 s by the time limit's upper
estimate; predict() reports its own time.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass, field, replace

from ..errors import SceneError
from ..scene.scene import Scene
from ..settings import RenderSettings
from ..wavefront.rays import RAY_KINDS
from .calibration import Calibration, load_calibration
from .pilot import Pilot, run_pilot
from .render import pixel_ranges
from .shutter import slice_count


@dataclass
class Prediction:
    seconds: float
    rmse: float | None
    rays: dict
    pilot_seconds: float
    costs: str                  # "calibrated" or "defaults"
    detail: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        return {"seconds": self.seconds, "rmse": self.rmse, "rays": dict(self.rays),
                "pilot_seconds": self.pilot_seconds, "costs": self.costs, **self.detail}

    def line(self) -> str:
        """'predicted 12.3 s, RMSE ≈ 0.010' for the CLI and the report."""
        error = "RMSE unknown (1 sample)" if self.rmse is None else f"RMSE ≈ {self.rmse:.3f}"
        note = "" if self.costs == "calibrated" else " (default costs: python -m core calibrate)"
        return f"predicted {self.seconds:.1f} s, {error}{note}"


def predict(scene: Scene, settings: RenderSettings | None = None, *,
            calibration: Calibration | None = None) -> dict:
    """{"seconds", "rmse", "rays": {kind: count}, ...} of core.render(scene, settings),
    before it runs (module docstring)."""
    return prediction(scene, settings, calibration=calibration).as_dict()


def prediction(scene: Scene, settings: RenderSettings | None = None, *,
               calibration: Calibration | None = None, pilot: Pilot | None = None,
               built: bool = False) -> Prediction:
    """As predict(); `built`: of a render handed the pilot's BVH (pilot.geometry)."""
    settings = settings or RenderSettings()
    settings.validate()
    if not isinstance(scene, Scene):
        raise SceneError(f"predict: expected a core.Scene, got {type(scene).__name__}")
    calibration = calibration or load_calibration()
    start = time.perf_counter()
    pilot = pilot or run_pilot(scene, settings)
    pilot_seconds = time.perf_counter() - start
    return extrapolate(pilot, scene, settings, calibration, pilot_seconds, built)


def extrapolate(pilot: Pilot, scene: Scene, settings: RenderSettings,
                calibration: Calibration, pilot_seconds: float = 0.0,
                built: bool = False) -> Prediction:
    """The frame's rays, time and error at `settings`, from a pilot of the same knobs;
    the samples may differ from the pilot's (a target picks them this way). `built`: the
    render is handed the pilot's BVH, so it builds nothing."""
    cam = scene.camera
    scale = pilot.ray_scale(settings, cam.width * cam.height)
    rays = {k: pilot.rays.get(k, 0) * scale for k in RAY_KINDS}
    weighted = sum(rays[k] * calibration.ray_seconds[k] for k in RAY_KINDS)
    chunks = len(pixel_ranges(cam.width * cam.height, settings.samples, settings.chunk_size))
    threads = min(settings.thread_count, chunks)
    # A batch's Python holds the GIL: on one thread at a time, whatever the threads.
    batches = pilot.batch_seconds * pilot.render_batches(settings, cam.width * cam.height)
    trace = batches + weighted * pilot.scene_factor(calibration) / speedup(pilot, calibration,
                                                                          threads)
    slices = time_slices(scene, settings)
    moving = slices > 1 and bool(scene.motion.instances or scene.motion.meshes)
    builds = slices if moving else 0 if built else 1
    build = builds * pilot.build_seconds
    seconds = build + slices * pilot.fixed_seconds + trace
    rmse = None
    if pilot.squared_error is not None:
        rmse = math.sqrt(pilot.squared_error * pilot.samples / settings.samples)
    return Prediction(seconds=seconds, rmse=rmse, rays=rays, pilot_seconds=pilot_seconds,
                      costs=calibration.source,
                      detail={"build_seconds": build, "trace_seconds": trace,
                              "time_slices": slices})


def time_slices(scene: Scene, settings: RenderSettings) -> int:
    """How many renders core.render makes of this scene: its time slices, 1 if still."""
    motion = getattr(scene, "motion", None)
    return slice_count(settings) if motion is not None and motion.moves else 1


def speedup(pilot: Pilot, calibration: Calibration, threads: int) -> float:
    """The pilot's own measure of the threads where it has one for this many, else the
    calibrated one."""
    if threads > 1 and pilot.speedup is not None:
        return pilot.speedup
    return calibration.speedup(threads)


def with_samples(settings: RenderSettings, samples: int) -> RenderSettings:
    """`settings` at another sample count (adaptive anti-aliasing's ceiling kept above)."""
    changed = replace(settings, samples=samples)
    if changed.adaptive_threshold > 0 and changed.max_samples <= samples:
        changed = replace(changed, max_samples=samples * 4)
    return changed
