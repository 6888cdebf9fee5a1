"""The render budget: peak memory estimated before any work, the chunk size lowered to fit,
an error naming the knob when nothing fits; threads never exceed the cores."""
import os
import warnings

import numpy as np
import pytest

import core
from core.integrator import budget as budget
from core.errors import BudgetWarning
from core.cli.render import memory_size
from core_helpers import ROOT

MiB = 2**20


def small_scene(width=64, height=48):
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(width, height)
    return scene


def test_the_estimate_grows_with_every_knob():
    scene = small_scene()
    scene.add_light(core.AreaLight(position=(0, 0, 4), direction=(0, 0, -1), size_x=1))
    base = core.RenderSettings(threads=1)
    total = lambda **kw: budget.estimate(scene, core.RenderSettings(**{**vars(base), **kw}),
                                         64 * 48).total
    assert total(area_samples=64) > total(area_samples=16)
    assert total(chunk_size=2**20) > total(chunk_size=4096)
    assert total(samples=2**17 // 2, chunk_size=1024) > total(samples=4, chunk_size=1024)
    assert budget.estimate(scene, base, 4000 * 4000).film > budget.estimate(scene, base,
                                                                            400 * 400).film


def test_the_chunk_size_shrinks_to_fit_and_the_image_stays_the_same():
    scene = small_scene(256, 192)
    roomy = core.render(scene, core.RenderSettings(samples=1, threads=1))
    assert roomy.stats["chunks"] == 1
    # Halfway between the peaks at chunk sizes 65,536 and 32,768: the second fits.
    at = lambda chunk: budget.estimate(scene, core.RenderSettings(
        samples=1, threads=1, chunk_size=chunk), 256 * 192).total
    limit = (at(65536) + at(32768)) // 2
    with pytest.warns(BudgetWarning, match=r"chunk size lowered from 65,536 to 32,768 rays "
                                           r"to fit the memory limit"):
        tight = core.render(scene, core.RenderSettings(samples=1, threads=1,
                                                       memory_limit=limit))
    assert tight.stats["chunks"] == 2
    assert np.array_equal(tight.image, roomy.image)


def test_nothing_fits_names_the_knob():
    with pytest.raises(core.SettingsError, match=r"more than the memory limit of 8.00 GiB.*"
                                                 r"lower the resolution \(film\).*"
                                                 r"--memory-limit"):
        core.render(small_scene(16000, 16000), core.RenderSettings(memory_limit=8 * 2**30))
    scene = small_scene()
    scene.add_light(core.AreaLight(position=(0, 0, 4), direction=(0, 0, -1), size_x=1))
    with pytest.raises(core.SettingsError, match=r"lower threads, samples or area_samples"):
        # (the time limit allows it, to reach the memory budget: tests/core/test_time_limit.py)
        core.render(scene, core.RenderSettings(samples=65536, area_samples=4096,
                                               memory_limit=8 * 2**30, time_limit=1e9))


def test_the_default_limit_is_three_quarters_of_physical_memory():
    total = budget.physical_memory()
    assert total and budget.memory_limit(core.RenderSettings()) == int(total * 0.75)
    assert budget.memory_limit(core.RenderSettings(memory_limit=123)) == 123


def test_threads_are_capped_at_the_cores():
    cores = os.cpu_count()
    assert core.RenderSettings(threads=1000).thread_count == cores
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = core.render(small_scene(32, 24), core.RenderSettings(samples=1, threads=1000,
                                                                      chunk_size=64))
    assert result.stats["threads"] <= cores


@pytest.mark.parametrize("text, size", [("8G", 8 * 2**30), ("512M", 512 * MiB),
                                        ("1.5GiB", int(1.5 * 2**30)), ("1000", 1000)])
def test_memory_limit_flag_sizes(text, size):
    assert memory_size(text) == size


@pytest.mark.parametrize("settings, message", [
    (dict(max_depth=1000), r"max_depth must be a whole number >= 0 and <= 256, got 1000"),
    (dict(samples=10**6), r"samples must be a whole number >= 1 and <= 65,536"),
    (dict(area_samples=5000), r"area_samples must be a whole number >= 1 and <= 4,096"),
    (dict(samples=True), r"samples must be a whole number"),
    (dict(cutoff="0.1"), r"cutoff must be a number, got '0.1'"),
    (dict(memory_limit=-1), r"memory_limit must be a whole number >= 0"),
])
def test_hard_limits_on_settings(settings, message):
    with pytest.raises(core.SettingsError, match=message):
        core.RenderSettings(**settings).validate()
