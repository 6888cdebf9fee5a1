"""What a ray of each kind costs on this machine, and what threads buy, as stored: the
prices the prediction (core/integrator/predict.py) and the time limit
(core/integrator/time_limit.py) read. core/integrator/calibration.py measures them; this
module only keeps them, so that what renders can read them without importing what
calibrates (which renders).
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..errors import SettingsError
from ..wavefront.rays import RAY_KINDS

# python -m core calibrate on the project's machine (2 cores, shared with other work at
# the time), 2026-12-24.
DEFAULT_RAY_SECONDS = {"camera": 0.34e-6, "reflection": 0.34e-6, "refraction": 0.34e-6,
                       "shadow": 0.30e-6, "glossy": 0.34e-6}
DEFAULT_SPEEDUP = 1.0        # all cores against one
CALIBRATION_FILE = "calibration.json"


@dataclass
class Calibration:
    ray_seconds: dict = field(default_factory=lambda: dict(DEFAULT_RAY_SECONDS))
    thread_speedup: float = DEFAULT_SPEEDUP     # at `cores` threads
    cores: int = 2
    source: str = "defaults"

    def speedup(self, threads: int) -> float:
        """Speed-up of `threads` threads over one, between 1 and the measured one."""
        if threads <= 1 or self.cores <= 1:
            return 1.0
        share = min(threads - 1, self.cores - 1) / (self.cores - 1)
        return 1.0 + (self.thread_speedup - 1.0) * share

    def as_dict(self) -> dict:
        return {"ray_seconds": self.ray_seconds, "thread_speedup": self.thread_speedup,
                "cores": self.cores}


def cache_folder() -> Path:
    explicit = os.environ.get("WHITTED_CACHE")
    if explicit:
        return Path(explicit)
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "whitted"


def load_calibration(folder: Path | None = None) -> Calibration:
    """This machine's calibration, or the defaults where there is none (or it is damaged)."""
    path = (folder or cache_folder()) / CALIBRATION_FILE
    try:
        doc = json.loads(path.read_text())
        costs = {k: float(doc["ray_seconds"][k]) for k in RAY_KINDS}
        speedup, cores = float(doc["thread_speedup"]), int(doc["cores"])
    except (OSError, ValueError, KeyError, TypeError):
        return Calibration()
    if not all(np.isfinite(v) and v >= 0 for v in costs.values()) or not speedup >= 1.0:
        return Calibration()
    return Calibration(costs, speedup, max(cores, 1), source="calibrated")


def save_calibration(calibration: Calibration, folder: Path | None = None) -> Path:
    folder = folder or cache_folder()
    try:
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / CALIBRATION_FILE
        path.write_text(json.dumps(calibration.as_dict(), indent=1) + "\n")
    except OSError as err:
        raise SettingsError(f"calibrate: cannot write to {folder}: {err.strerror}") from None
    return path
