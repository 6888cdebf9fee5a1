"""Render to a target: an error to reach (target_error) or a time to fit (time_budget).

core.render is this module's `render`: without a target it is one pass of
core/integrator/render.py (whose stats leave the prediction's keys None). With one,
a pilot (core/integrator/pilot.py) prices the frame first, and the sample count is the
knob it turns: the fewest samples whose predicted RMSE is `AIM` of the target, or the
most whose predicted time fits `AIM` of the budget (what the pilot took already
deducted). The other knobs stay as given (a preset picks them); their bias is not what
samples can buy down, so a target below it is not reached, and the report says so.

Then it refines while rendering, in passes of fresh samples (another seed) averaged in
by their counts: after each pass, the picture's own error estimate (the error pass,
core/wavefront/error.py) says whether the error is reached, and the pass's measured cost
per sample how many more fit the time left. At most MAX_PASSES passes. A refinement pass
still running when the budget ends is stopped and left out.
"""
from __future__ import annotations

import math
import time
from dataclasses import replace

from ..errors import SettingsError
from ..limits import MAX_SAMPLES
from ..settings import RenderSettings
from ..wavefront.film import check_passes
from . import allocator, collection
from .calibration import load_calibration
from .combine import combine
from .pilot import run_pilot
from .predict import extrapolate, with_samples
from .render import RenderResult
from .shutter import render as render_once

AIM = 0.85          # of the target error, or of the time left
# The first pass of a target error takes this share of the samples the pilot asks for:
# the pilot extrapolates 1/sqrt(N) from a few samples, and stratified pixels converge
# faster (measured: 0.6-0.7 E reached when all were taken at once); the picture's own
# estimate, better at the higher count, then says how many more.
FIRST_SHARE = 0.6
FIRST_BUDGET_SHARE = 0.8
PILOT_SHARE = 0.15   # of a time budget, at most, for the pilot's rows
MAX_PASSES = 3
MIN_EXTRA_SHARE = 0.25   # a later pass of fewer samples than this share of the first is not worth its fixed cost


@collection.paused_for_start_up()      # as the integrator's render: this one is outermost
def render(scene, settings: RenderSettings | None = None, **kwargs) -> RenderResult:
    """core.render: one pass, or passes until a target (module docstring)."""
    settings = settings or RenderSettings()
    settings.validate()
    if not (settings.target_error or settings.time_budget):
        return render_once(scene, settings, **kwargs)
    if kwargs.get("passes") is not None:      # the refinement reads the error pass
        kwargs["passes"] = set(check_passes(kwargs["passes"])) | {"error"}
    return render_to_target(scene, settings, **kwargs)


def render_to_target(scene, settings: RenderSettings, **kwargs) -> RenderResult:
    # The pilot's and each pass's freed memory serve the next pass: handed back between
    # them, a pass touched its pages anew (20-150k page faults at 1920x1080, 0.2-0.9 s).
    with allocator.held():
        return _render_to_target(scene, settings, **kwargs)


def _render_to_target(scene, settings: RenderSettings, **kwargs) -> RenderResult:
    start = time.perf_counter()
    untargeted = replace(settings, target_error=0.0, time_budget=0.0)
    calibration = load_calibration()
    pilot = run_pilot(scene, untargeted, cancel=kwargs.get("cancel"),
                      time_limit=PILOT_SHARE * settings.time_budget or None)
    # Every pass is handed the pilot's BVH: none builds one, so none is priced.
    price = lambda n: extrapolate(pilot, scene, with_samples(untargeted, n), calibration,  # noqa: E731
                                  built=True)
    samples = first_samples(settings, price, time.perf_counter() - start)
    samples = enough_for_the_shutter(scene, settings, samples)
    planned = price(samples)
    if kwargs.get("notify") is not None:
        kwargs["notify"](f"{planned.line()} with {samples} samples")
    passes, results = [samples], []
    # The pilot's BVH serves every pass (a mesh's build is timed once, by the pilot).
    kwargs.setdefault("geometry", pilot.geometry)
    keep = kwargs.pop("keep_geometry", False)
    while True:
        ends = budget_end(settings, start, results, kwargs.get("cancel"))
        result = render_once(scene, replace(with_samples(untargeted, passes[-1]),
                                            seed=settings.seed + len(results)),
                             keep_geometry=True,
                             **(kwargs if ends is None else dict(kwargs, cancel=ends)))
        if ends is not None and ends.reached and result.stats["cancelled"]:
            passes.pop()        # cut short by the budget, not the user: left out whole
            break
        results.append(result)
        kwargs["geometry"] = results[-1].geometry
        combined = combine(results, passes)
        more = more_samples(settings, combined, results[-1], sum(passes), passes[0],
                            time.perf_counter() - start)
        if not more or len(results) == MAX_PASSES or combined.stats["cancelled"]:
            break
        passes.append(more)
    combined.stats.update(
        predicted_seconds=planned.seconds, predicted_rmse=planned.rmse,
        target={"error": settings.target_error or None,
                "budget": settings.time_budget or None, "passes": passes,
                "pilot_seconds": time.perf_counter() - start - sum(
                    r.stats["seconds"]["total"] for r in results),
                "costs": calibration.source,
                "reached": reached(settings, combined, time.perf_counter() - start)})
    combined.stats["seconds"]["total"] = time.perf_counter() - start
    combined.geometry = results[-1].geometry if keep else None
    return combined


class BudgetEnd:
    """A refinement pass's cancel under a time budget: the user's own, or the budget's end,
    which it remembers (`reached`): such a pass is left out whole, where one the user
    cancelled is kept, as before. The first pass always runs whole, since it is the
    picture; so a prediction that shared cores made too low costs the budget at most the
    chunks in flight at its end."""

    def __init__(self, deadline: float, user=None):
        self.deadline, self.user, self.reached = deadline, user, False

    def __call__(self) -> bool:
        if self.user is not None and self.user():
            return True
        self.reached = time.perf_counter() > self.deadline
        return self.reached


def budget_end(settings, start: float, results: list, user_cancel) -> BudgetEnd | None:
    """The cancel of the next pass where it is a refinement under a time budget."""
    if not (settings.time_budget and results):
        return None
    return BudgetEnd(start + settings.time_budget, user_cancel)


def first_samples(settings: RenderSettings, price, spent: float) -> int:
    """The first pass's samples: enough for the error, as many as the time allows."""
    ceiling = MAX_SAMPLES
    if settings.time_budget:
        left = AIM * (settings.time_budget - spent)
        one = price(1).seconds
        if one > left:
            raise SettingsError(
                f"time budget of {settings.time_budget:g} s is shorter than one sample of "
                f"this frame (predicted {one:.2f} s with {spent:.2f} s spent on the pilot): "
                f"raise --time-budget or lower the resolution")
        # Most of what is predicted to fit, not all: the pass then measures what a sample
        # costs now (these cores are shared, a prediction can be 30 % off), and the next
        # pass takes what is left of the budget at that price. Not half: passes of fresh
        # samples average to less than one pass of as many stratified ones (half and half:
        # 78 samples gave the RMSE that 64 in one pass beat by 1.35x; 0.8 first, 1.12x).
        ceiling = max(1, int(FIRST_BUDGET_SHARE * fit_samples(price, left, ceiling)))
    if not settings.target_error:
        return ceiling
    error = price(1).rmse
    if error is None:
        return min(ceiling, settings.samples)
    needed = FIRST_SHARE * (error / (AIM * settings.target_error)) ** 2
    return int(min(max(math.ceil(needed), 1), ceiling))


def enough_for_the_shutter(scene, settings: RenderSettings, samples: int) -> int:
    """A moving scene's first pass takes time_samples samples at least (a target error
    alone): the pilot prices one instant, and the error estimate of a pass sees its
    samples' spread, not the strobing of too few time slices."""
    motion = getattr(scene, "motion", None)
    if settings.time_budget or motion is None or not motion.moves:
        return samples
    return min(max(samples, settings.time_samples), MAX_SAMPLES)


def fit_samples(price, seconds: float, ceiling: int) -> int:
    """The most samples (by bisection; time grows with them) predicted to take `seconds`."""
    low, high = 1, ceiling
    while low < high:
        mid = (low + high + 1) // 2
        low, high = (mid, high) if price(mid).seconds <= seconds else (low, mid - 1)
    return low


def more_samples(settings, combined, last, total: int, first: int, spent: float) -> int:
    """Samples of one more pass, 0 when the target is reached or nothing more fits."""
    wanted = MAX_SAMPLES - total
    estimate = combined.stats["estimated_rmse"]
    if settings.target_error:
        if estimate is None or estimate <= settings.target_error:
            return 0
        wanted = min(wanted, math.ceil(total * ((estimate / (AIM * settings.target_error))
                                                ** 2 - 1)))
    fits = MAX_SAMPLES - total
    if settings.time_budget:
        per_sample = last.stats["seconds"]["total"] / max(last.stats["samples_per_pixel"], 1e-9)
        fits = int(AIM * (settings.time_budget - spent) / per_sample)
        wanted = min(wanted, fits)
    if wanted < max(1, MIN_EXTRA_SHARE * first):
        return 0
    # A pass of one sample traces the pixels' centres again (core/reference/stages.py),
    # which takes none of the anti-aliasing's error away: two jittered ones, where they fit.
    return wanted if wanted > 1 else (2 if fits >= 2 else 0)


def reached(settings, combined, spent: float) -> bool:
    ok = True
    if settings.target_error:
        estimate = combined.stats["estimated_rmse"]
        ok = estimate is not None and estimate <= settings.target_error
    if settings.time_budget:
        ok = ok and spent <= settings.time_budget
    return ok
