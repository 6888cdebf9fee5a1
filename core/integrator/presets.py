"""Quality presets Draft / Preview / Final, chosen from the accuracy/time study.

Each preset is a point on the Pareto front of error against time that bench/accuracy/study.py
measures on the bundled scenes (docs/accuracy.md). The same run writes each preset's time
relative to Final into preset_costs.json beside this file, which the Blender panel quotes.
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

from ..errors import SettingsError
from ..settings import RenderSettings

PRESETS: dict[str, dict] = {
    # One sample, shallow mirrors and glass: for placing objects and lights.
    "draft": dict(samples=1, adaptive_threshold=0.0, max_depth=3, cutoff=3e-2,
                  area_samples=4, glossy_samples=2),
    # Four samples; glass traced through, branches under 1 % left out (the study finds
    # them invisible on the glass stack).
    "preview": dict(samples=4, adaptive_threshold=0.0, max_depth=12, cutoff=1e-2,
                    area_samples=8, glossy_samples=4),
    # Sixteen samples, the reference's depth. Glossy samples in all three: the knee of
    # bench/accuracy/glossy.py's sweep (docs/accuracy.md); more camera samples average the
    # lobe too.
    "final": dict(samples=16, adaptive_threshold=0.0, max_depth=16, cutoff=3e-3,
                  area_samples=16, glossy_samples=8),
}
PRESET_NAMES = tuple(PRESETS)
COSTS_FILE = Path(__file__).with_name("preset_costs.json")


def preset_settings(name: str, base: RenderSettings | None = None) -> RenderSettings:
    """`base` (default settings if None) with the quality knobs of preset `name`."""
    if name not in PRESETS:
        raise SettingsError(f"unknown preset {name!r}: choose one of {', '.join(PRESET_NAMES)}")
    return replace(base or RenderSettings(), **PRESETS[name])


def preset_costs() -> dict[str, float]:
    """Each preset's measured render time relative to Final ({} before the first study)."""
    try:
        return {k: float(v) for k, v in json.loads(COSTS_FILE.read_text()).items()}
    except (OSError, ValueError):
        return {}
