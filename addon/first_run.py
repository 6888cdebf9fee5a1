"""The add-on's first-run step: calibrate the time predictions on this machine, in the
background (core/integrator/calibration.py, the same as `python -m core calibrate`).

It starts after the first final render of an interactive session, when the kernels are
loaded already, so that the thread only traces: the kernels run without the GIL, and
Python holds it only between their calls, a few milliseconds at a time. Until it is done
(about half a minute) predictions run on the default costs and say so. Headless
(`blender -b`) sessions and WHITTED_NO_CALIBRATION=1 skip it.
"""
from __future__ import annotations

import os
import threading

from ..core.integrator.calibration import (
    cache_folder,
    calibrate,
    load_calibration,
    save_calibration,
)

STATE = {"thread": None, "status": "", "error": ""}


def wanted(background: bool) -> bool:
    return (not background and not os.environ.get("WHITTED_NO_CALIBRATION")
            and STATE["thread"] is None and load_calibration().source == "defaults")


def start(background: bool, folder=None) -> threading.Thread | None:
    """Calibrate on a daemon thread if this session should (see `wanted`)."""
    if not wanted(background):
        return None
    thread = threading.Thread(target=_run, args=(folder,), name="whitted-calibrate",
                              daemon=True)
    STATE["thread"] = thread
    STATE["status"] = "calibrating the time predictions"
    thread.start()
    return thread


def _run(folder) -> None:
    try:
        save_calibration(calibrate(progress=lambda line: None), folder or cache_folder())
        STATE["status"] = "calibrated"
    except Exception as err:        # a failed calibration leaves the defaults, said once
        STATE["status"] = "calibration failed: predictions use default costs"
        STATE["error"] = f"{type(err).__name__}: {err}"
