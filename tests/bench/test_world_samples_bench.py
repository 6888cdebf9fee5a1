"""bench/accuracy/world_samples.py's parts: its sky-lit scene is lit by the sky alone, more
world samples bring it nearer its reference, and the section reads its knee from the rows
(the figures are the full run's)."""
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import core  # noqa: E402
from bench.accuracy.world_samples import section, sky_lit_scene  # noqa: E402
from bench.common.metrics import errors  # noqa: E402


def test_the_sky_alone_lights_the_scene_and_more_samples_come_nearer():
    scene = sky_lit_scene(48, 27)
    assert not scene.lights and scene.world.lighting == "light"
    base = core.RenderSettings(samples=4, threads=1)
    reference = core.render(scene, replace(base, world_samples=128)).image
    few = core.render(scene, replace(base, world_samples=1))
    many = core.render(scene, replace(base, world_samples=16))
    assert np.isfinite(many.image).all() and many.image.mean() > 0.01
    assert many.stats["rays"]["shadow"] > 8 * few.stats["rays"]["shadow"]
    assert errors(many.image, reference)["rmse"] < errors(few.image, reference)["rmse"]


def test_section_names_the_first_setting_within_five_percent_of_the_last():
    rows = [dict(world_samples=n, seconds=0.1 * n, shadow_rays=100 * n, rmse=e)
            for n, e in ((1, 0.05), (2, 0.03), (4, 0.0209), (8, 0.0201), (16, 0.02))]
    doc = dict(date="d", size=(8, 8), samples=4, reference=dict(samples=16, world_samples=256),
               reference_seconds=1.0, rows=rows, load_average=[1.0, 1.0])
    text = "\n".join(section(doc))
    assert "From 4 world samples on" in text and "| 16 | 1.60 | 1,600 | 0.0200 |" in text
