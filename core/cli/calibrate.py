"""`python -m core calibrate`: measure what rays cost here, for core.predict (core/integrator/
calibration.py), and keep it in the user's cache."""
from __future__ import annotations

import sys

from ..errors import SettingsError
from ..integrator.calibration import calibrate, cache_folder, save_calibration


def add_calibrate_command(sub) -> None:
    c = sub.add_parser("calibrate", help="measure the cost of each kind of ray on this "
                       "machine, for the time predictions (about half a minute)")
    c.add_argument("--quiet", action="store_true", help="only the result")


def run_calibrate(args) -> int:
    say = (lambda line: None) if args.quiet else (lambda line: print(line, file=sys.stderr))
    measured = calibrate(progress=say)
    try:
        path = save_calibration(measured, cache_folder())
    except SettingsError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    costs = ", ".join(f"{k} {v * 1e6:.2f} µs" for k, v in measured.ray_seconds.items())
    print(f"{path}: per ray {costs}; {measured.cores} threads "
          f"{measured.thread_speedup:.2f}x one", file=sys.stderr)
    return 0
