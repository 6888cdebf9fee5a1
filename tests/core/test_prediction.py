"""Render to a target (issue 25): the error pass, core.predict, target error, time budget,
calibration. Timings are the benchmark's (bench/accuracy/prediction.py); here only what a
prediction and a target must do whatever the machine's speed."""
import json
import math
import subprocess
import sys

import numpy as np
import pytest
from core_helpers import ROOT, three_spheres

import core
from core.integrator.calibration import (
    Calibration,
    load_calibration,
    ray_prices,
    save_calibration,
)
from core.integrator.pilot import pilot_windows, run_pilot
from core.wavefront.error import estimated_rmse, neighbour_pairs, srgb_slope

sys.path.insert(0, str(ROOT))
from bench.common.metrics import rmse  # noqa: E402


@pytest.fixture(scope="module")
def scene():
    return three_spheres(96, 54)


@pytest.fixture(scope="module")
def reference(scene):
    return core.render(scene, core.RenderSettings(samples=256)).image


# -- the error pass ---------------------------------------------------------------------------
def test_neighbour_pairs_join_adjacent_strata_of_the_grid():
    a, b = neighbour_pairs(4)                       # a 2 x 2 grid
    assert sorted(zip(a.tolist(), b.tolist())) == [(0, 1), (0, 2), (1, 3), (2, 3)]
    assert len(neighbour_pairs(1)[0]) == 0


def test_srgb_slope_matches_the_curve_numerically():
    x = np.array([0.001, 0.01, 0.2, 0.7])
    encode = lambda v: np.where(v <= 0.0031308, 12.92 * v, 1.055 * v ** (1 / 2.4) - 0.055)
    numeric = (encode(x + 1e-7) - encode(x - 1e-7)) / 2e-7
    assert np.allclose(srgb_slope(x), numeric, rtol=1e-3)


def test_estimated_rmse_follows_the_measured_error(scene, reference):
    """Within 35 % of the RMSE against a 256-sample reference, and falling with samples."""
    estimates = []
    for n in (4, 16):
        result = core.render(scene, core.RenderSettings(samples=n, seed=3))
        measured = rmse(result.image, reference)
        estimate = result.stats["estimated_rmse"]
        assert 0.65 * measured <= estimate <= 1.35 * measured, (n, estimate, measured)
        estimates.append(estimate)
        error = result.passes["error"]
        assert error.shape == (scene.camera.height, scene.camera.width)
        assert np.isfinite(error).all() and (error >= 0).all()
    assert estimates[1] < 0.7 * estimates[0]


def test_error_pass_is_zero_where_the_picture_is_flat():
    flat = core.Scene()
    flat.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=flat.add_material(
        core.Material(diffuse=0.5)))
    flat.add_light(core.SunLight(direction=(0, 0, -1), strength=1))
    flat.camera = core.Camera.look_at(eye=(0, -1, 5), target=(0, 0, 0), width=16, height=16)
    result = core.render(flat, core.RenderSettings(samples=4))
    assert result.stats["estimated_rmse"] == pytest.approx(0.0, abs=1e-6)


def test_an_untracked_error_pass_has_no_estimate(scene):
    lean = core.render(scene, core.RenderSettings(samples=4), passes=("depth",))
    assert lean.stats["estimated_rmse"] is None and "error" not in lean.passes
    assert estimated_rmse(np.zeros((0, 2, 3)), np.zeros(0)) is None


def test_every_render_has_the_prediction_keys(scene):
    stats = core.render(scene, core.RenderSettings(samples=2)).stats
    assert {"predicted_seconds", "predicted_rmse", "estimated_rmse"} <= stats.keys()


# -- core.predict -----------------------------------------------------------------------------
def test_predict_counts_the_rays_of_the_render(scene):
    settings = core.RenderSettings(samples=4)
    predicted = core.predict(scene, settings)
    actual = core.render(scene, settings).stats["rays"]
    assert predicted["seconds"] > 0 and math.isfinite(predicted["seconds"])
    for kind, count in actual.items():
        assert predicted["rays"][kind] == pytest.approx(count, rel=0.2, abs=50), kind


@pytest.mark.parametrize("samples", [1, 2])
def test_predict_counts_the_rays_of_an_adaptive_render(samples):
    """The pilot refines as the render does, from the render's own first pass: piloted at
    two samples, a one-sample adaptive render was priced at 0.6-0.8 of its rays."""
    scene = three_spheres(240, 135)
    settings = core.RenderSettings(samples=samples, adaptive_threshold=0.05,
                                   max_samples=16)
    predicted = core.predict(scene, settings)
    actual = core.render(scene, settings).stats
    assert actual["refined_pixels"] > 0
    assert sum(predicted["rays"].values()) == pytest.approx(sum(actual["rays"].values()),
                                                            rel=0.15)
    assert predicted["rmse"] is not None                 # the one-sample bands' probes


def test_ray_scale_follows_camera_samples_and_the_share_refined():
    from core.integrator.pilot import Pilot
    # 100 pixels at 2 samples, 10 of them refined with 7 of the 14 extra samples they
    # could have had: 270 camera samples.
    pilot = Pilot(pixels=100, samples=2, rays={"camera": 270}, trace_seconds=1.0,
                  row_times=[], build_seconds=0.0, fixed_seconds=0.0, squared_error=None,
                  refined_share=0.1, max_samples=16)
    adaptive = core.RenderSettings(samples=1, adaptive_threshold=0.05, max_samples=16)
    # 1000 pixels at 1 sample, 100 refined by half of their 15 extra: 1750 samples.
    assert pilot.ray_scale(adaptive, 1000) == pytest.approx(1750 / 270)
    assert pilot.ray_scale(core.RenderSettings(samples=4), 1000) == pytest.approx(
        4000 / 270)
    same = core.RenderSettings(samples=2, adaptive_threshold=0.05, max_samples=16)
    assert pilot.ray_scale(same, 1000) == pytest.approx(10.0)   # as the pilot traced


def test_renders_held_together_give_their_memory_back_once(monkeypatch):
    from core.integrator import allocator
    trims = []
    monkeypatch.setitem(allocator._state, "kept", True)
    monkeypatch.setattr(allocator, "_glibc", lambda: type(
        "Libc", (), {"malloc_trim": staticmethod(lambda pad: trims.append(pad))})())
    with allocator.held():
        allocator.release()
        allocator.release()
        assert trims == []
    assert trims == [0]
    allocator.release()
    assert trims == [0, 0]


def test_predicted_rmse_scales_with_samples(scene):
    few = core.predict(scene, core.RenderSettings(samples=4))
    many = core.predict(scene, core.RenderSettings(samples=64))
    assert many["rmse"] == pytest.approx(few["rmse"] / 4, rel=0.35)
    assert many["seconds"] > few["seconds"]


def test_pilot_counts_the_batches_of_the_render_and_prices_them_apart():
    """The pilot's rows are short batches: it times what a batch costs besides its rays
    and counts the render's batches within 30 %."""
    scene = three_spheres(320, 180)
    settings = core.RenderSettings(samples=1, adaptive_threshold=0.05, max_samples=16,
                                   chunk_size=8192, threads=1)
    pilot = run_pilot(scene, settings)
    stats = core.render(scene, settings).stats
    assert stats["batches"] > stats["traced_chunks"] > stats["chunks"] > 1
    assert pilot.batch_seconds > 0
    assert pilot.render_batches(settings, 320 * 180) == pytest.approx(stats["batches"],
                                                                     rel=0.3)


def test_a_scenes_batch_cost_is_timed_only_where_it_could_move_the_time():
    """Timing the batches costs the pilot renders of its own: where even a batch cost
    BATCH_SECONDS_SPREAD off the typical one moves the render by less than BATCH_SHARE,
    the typical figure is taken instead."""
    from dataclasses import replace
    from core.integrator.pilot import Pilot, batches_matter
    pilot = Pilot(pixels=1000, samples=1, rays={"camera": 1000}, trace_seconds=1.0,
                  row_times=[], build_seconds=0.0, fixed_seconds=0.0, squared_error=None,
                  batches_per_chunk=20)
    settings = core.RenderSettings(samples=1, chunk_size=65536)
    # 100,000 pixels: 100 s of rays in 2 chunks of 20 batches (4 ms at the spread)
    assert not batches_matter(pilot, settings, 100_000)
    # the same rays in 1,563 chunks of 64: 31,260 batches, 3.1 s at the spread, over 3 %
    assert batches_matter(pilot, replace(settings, chunk_size=64), 100_000)
    # the pilot's own rows of 300 batches: 30 ms of its 1 s would be priced as rays
    rows = replace(pilot, row_times=[(0.5, {}, 150), (0.5, {}, 150)])
    assert batches_matter(rows, settings, 100_000)
    assert not batches_matter(replace(pilot, row_times=[(1.0, {}, 290)]), settings, 100_000)


def test_a_render_handed_the_pilots_bvh_builds_nothing_and_is_predicted_so():
    """The CLI hands the pilot's BVH to the render: a big mesh is built once, and the
    prediction of that render leaves the build out."""
    from core.integrator.predict import prediction
    from core.scene.generators import uv_sphere
    scene = three_spheres(96, 54)
    v, t, n, _ = uv_sphere((0.0, 0.0, -3.0), 1.0, segments=600, rings=300)
    scene.add_mesh(v, t, 0, normals=n)
    settings = core.RenderSettings(samples=1)
    pilot = run_pilot(scene, settings)
    alone = prediction(scene, settings, pilot=pilot)
    handed = prediction(scene, settings, pilot=pilot, built=True)
    assert alone.seconds - handed.seconds == pytest.approx(pilot.build_seconds)
    assert pilot.build_seconds > 0
    built_again = core.render(scene, settings).stats["seconds"]["build"]
    reused = core.render(scene, settings, geometry=pilot.geometry).stats["seconds"]["build"]
    assert reused < built_again / 3, (reused, built_again)


def test_pilot_of_a_small_but_dear_frame_traces_a_few_pixels_not_the_frame():
    """A frame smaller than a pilot, of 40 area lights of 4,096 samples: the pilot's share
    of the frame is bounded by its estimated time, not the whole frame twice over."""
    from core.scene.lights import AreaLight
    scene = three_spheres(32, 24)
    scene.lights[:] = [AreaLight(position=(i * 0.1 - 2, -2, 4), power=50) for i in range(40)]
    settings = core.RenderSettings(samples=1, area_samples=4096, threads=1)
    assert pilot_windows(32, 24, 2) == [(0, 0, 32, 24)]       # a cheap frame: all of it
    pilot = run_pilot(scene, settings)
    # Two windows at least, each a piece of a row; how many more fit its 5 s depends on
    # the machine's load (3 pixels on a CI machine shared with other work).
    assert 2 <= pilot.pixels <= 32 * 24 // 4
    assert pilot.rays["shadow"] > 0


def test_pilot_windows_shrink_to_pieces_of_rows_for_a_small_budget():
    pieces = pilot_windows(1920, 1080, 4, camera_rays=400)
    assert len(pieces) == 4 and all(w[3] - w[1] == 1 for w in pieces)
    assert all(w[2] - w[0] == 25 for w in pieces) and pieces[0][1] < pieces[-1][1]
    assert all(w[2] - w[0] == 1 for w in pilot_windows(32, 24, 2, camera_rays=1))


def test_more_batches_for_the_same_rays_in_smaller_chunks(scene):
    big = core.render(scene, core.RenderSettings(samples=2, threads=1)).stats
    small = core.render(scene, core.RenderSettings(samples=2, threads=1, chunk_size=64)).stats
    assert small["rays"] == big["rays"]
    assert small["traced_chunks"] == math.ceil(96 * 54 * 2 / 64) and big["traced_chunks"] == 1
    assert small["batches"] > 10 * big["batches"]


def test_pilot_bands_spread_over_the_frame_each_a_batch_of_a_render_s_kind():
    bands = pilot_windows(1920, 1080, 4)
    assert 4 <= len(bands) <= 64 and all(w[2] - w[0] == 1920 for w in bands)
    assert all((w[3] - w[1]) * 1920 * 4 >= 4096 for w in bands)
    ys = [w[1] for w in bands]
    assert ys == sorted(ys) and all(a[3] <= b[1] for a, b in zip(bands, bands[1:]))
    assert ys[0] < 1080 / len(bands) and ys[-1] > 1080 * (1 - 1 / len(bands))
    assert all(0 <= w[1] < w[3] <= 1080 for w in bands)
    assert pilot_windows(32, 18, 4) == [(0, 0, 32, 18)]


def test_predict_refuses_what_render_refuses(scene):
    with pytest.raises(core.SettingsError, match="samples"):
        core.predict(scene, core.RenderSettings(samples=0))
    with pytest.raises(core.SceneError, match="expected a core.Scene"):
        core.predict("scene.json")


# -- targets ----------------------------------------------------------------------------------
@pytest.mark.parametrize("target", [0.05, 0.02])
def test_target_error_is_reached_and_not_exceeded_wastefully(scene, reference, target):
    result = core.render(scene, core.RenderSettings(target_error=target))
    measured = rmse(result.image, reference)
    assert 0.5 * target <= measured <= 1.3 * target, measured
    assert result.stats["estimated_rmse"] <= target
    assert result.stats["target"]["reached"]
    assert result.stats["predicted_rmse"] is not None
    assert result.stats["samples_per_pixel"] == sum(result.stats["target"]["passes"])


def test_passes_of_fresh_samples_average_to_a_better_image(scene, reference):
    """Two passes under a budget are not the same samples twice: the error falls."""
    from core.integrator.target import combine
    one = core.render(scene, core.RenderSettings(samples=4, seed=0))
    two = core.render(scene, core.RenderSettings(samples=4, seed=1))
    both = combine([one, two], [4, 4])
    assert rmse(both.image, reference) < 0.85 * rmse(one.image, reference)
    assert both.stats["estimated_rmse"] == pytest.approx(
        one.stats["estimated_rmse"] / math.sqrt(2), rel=0.15)
    assert (both.passes["samples"] == 8).all()


def test_time_budget_shorter_than_a_sample_is_a_clear_error(scene):
    with pytest.raises(core.SettingsError, match="shorter than one sample"):
        core.render(scene, core.RenderSettings(time_budget=1e-6))


def test_time_budget_renders_and_says_what_it_planned(scene):
    result = core.render(scene, core.RenderSettings(time_budget=3.0))
    target = result.stats["target"]
    assert target["budget"] == 3.0 and target["passes"][0] >= 1
    assert result.stats["predicted_seconds"] > 0


def test_a_refinement_pass_past_the_budget_is_stopped_and_left_out(scene, monkeypatch):
    """The machine stalls as the second pass starts (the clock jumps past the budget): the
    pass stops at its first chunk and is left out; the picture is the first pass's, whole,
    not cancelled. The user's own cancel still cancels (the pass is kept, as before)."""
    import time
    from core.integrator import target
    real_render, real_clock, late, calls = target.render_once, time.perf_counter, [0.0], []

    def render_once(*args, **kwargs):
        calls.append(kwargs)
        if len(calls) == 2:
            late[0] = 100.0
        return real_render(*args, **kwargs)

    monkeypatch.setattr(target, "render_once", render_once)
    monkeypatch.setattr(target, "more_samples", lambda *args: 4)
    monkeypatch.setattr(time, "perf_counter", lambda: real_clock() + late[0])
    result = core.render(scene, core.RenderSettings(time_budget=3.0))
    first = result.stats["target"]["passes"]
    assert len(calls) == 2 and len(first) == 1
    assert "cancel" not in calls[0] and calls[1]["cancel"]()
    assert not result.stats["cancelled"]
    assert result.stats["samples_per_pixel"] == first[0]
    assert not result.stats["target"]["reached"]      # the budget was over: said so
    users = target.BudgetEnd(real_clock() - 2, lambda: True)    # past the end, and the user's
    assert users() and not users.reached


@pytest.mark.parametrize("field,value", [("target_error", -0.1), ("target_error", 1.5),
                                         ("target_error", math.nan),
                                         ("time_budget", -1.0), ("time_budget", math.inf),
                                         ("time_budget", math.nan), ("target_error", "0.1")])
def test_bad_targets_are_refused_naming_the_field(scene, field, value):
    with pytest.raises(core.SettingsError, match=field):
        core.render(scene, core.RenderSettings(**{field: value}))


def test_one_pass_render_refuses_a_target_it_would_ignore(scene):
    from core.integrator.render import render as render_once
    with pytest.raises(core.SettingsError, match="target_error"):
        render_once(scene, core.RenderSettings(target_error=0.1))


# -- the cores' probe -------------------------------------------------------------------------
def test_the_cores_probe_gives_a_speedup_between_one_and_the_threads():
    from core.integrator.cores import compute_speedup, compute_times
    if core.integrator.backend.backend_name() != "numba":
        assert compute_speedup(2) is None                # nothing to probe without kernels
        return
    assert compute_speedup(1) is None
    one, many = compute_times(2, 0.005)
    assert 0 < one < 1 and 0 < many < 1                  # sized to the seconds asked
    assert 1.0 <= compute_speedup(2) <= 2.0


# -- calibration ------------------------------------------------------------------------------
def test_ray_prices_recover_the_prices_of_made_up_renders():
    hit, shadow = 2e-7, 5e-7
    kinds = ("camera", "reflection", "refraction", "glossy")
    make = lambda traced, shadows: (dict(dict.fromkeys(kinds, traced / 4), shadow=shadows),
                                    hit * traced + shadow * shadows)
    prices = ray_prices([make(1000, 0), make(3000, 0)], [make(1000, 4000), make(2000, 500)])
    assert prices["camera"] == pytest.approx(hit) and prices["shadow"] == pytest.approx(shadow)


def test_calibration_round_trips_and_a_damaged_file_means_defaults(tmp_path):
    assert load_calibration(tmp_path).source == "defaults"
    mine = Calibration(dict.fromkeys(core.integrator.calibration.RAY_KINDS, 1e-7), 1.6, 4,
                       "calibrated")
    save_calibration(mine, tmp_path)
    back = load_calibration(tmp_path)
    assert back.source == "calibrated" and back.thread_speedup == 1.6
    assert back.speedup(1) == 1.0 and back.speedup(4) == pytest.approx(1.6)
    (tmp_path / "calibration.json").write_text(json.dumps({"ray_seconds": "x"}))
    assert load_calibration(tmp_path).source == "defaults"


def test_calibrate_measures_and_the_prediction_says_it_is_calibrated(tmp_path, monkeypatch,
                                                                     scene):
    monkeypatch.setenv("WHITTED_CACHE", str(tmp_path))
    measured = core.calibrate(size=(32, 18), progress=lambda line: None)
    assert all(v > 0 for v in measured.ray_seconds.values())
    save_calibration(measured)
    assert core.predict(scene, core.RenderSettings(samples=2))["costs"] == "calibrated"


# -- the command line -------------------------------------------------------------------------
def cli(*args, env=None):
    return subprocess.run([sys.executable, "-m", "core", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=300)


def test_cli_prints_the_prediction_first_then_predicted_against_measured(tmp_path):
    out = tmp_path / "a.png"
    run = cli("render", "scenes/three_spheres.json", "-o", str(out), "--width", "64",
              "--height", "36", "--quiet")
    assert run.returncode == 0, run.stderr
    lines = run.stderr.splitlines()
    assert lines[0].startswith("predicted ") and "RMSE ≈" in lines[0]
    assert any(line.startswith("predicted ") and "measured" in line for line in lines[1:])


def test_cli_no_predict_renders_at_once_and_refuses_a_target(tmp_path):
    out = tmp_path / "a.png"
    run = cli("render", "scenes/three_spheres.json", "-o", str(out), "--width", "64",
              "--height", "36", "--quiet", "--no-predict")
    assert run.returncode == 0 and out.exists(), run.stderr
    assert not any(line.startswith("predicted") for line in run.stderr.splitlines())
    assert any(line.startswith("measured ") for line in run.stderr.splitlines())
    refused = cli("render", "scenes/three_spheres.json", "-o", str(tmp_path / "b.png"),
                  "--no-predict", "--time-budget", "5")
    assert refused.returncode == 2 and "--no-predict" in refused.stderr
    assert "Traceback" not in refused.stderr and not (tmp_path / "b.png").exists()


def test_cli_target_error_reports_the_target(tmp_path):
    run = cli("render", "scenes/three_spheres.json", "-o", str(tmp_path / "a.png"), "--width",
              "64", "--height", "36", "--quiet", "--target-error", "0.05")
    assert run.returncode == 0, run.stderr
    assert "target reached" in run.stderr and "with " in run.stderr.splitlines()[0]


@pytest.mark.parametrize("flag,value", [("--target-error", "0"), ("--target-error", "-1"),
                                        ("--target-error", "nan"), ("--target-error", "2"),
                                        ("--time-budget", "inf"), ("--time-budget", "0"),
                                        ("--time-budget", "١")])
def test_cli_refuses_bad_targets_in_one_line(tmp_path, flag, value):
    run = cli("render", "scenes/three_spheres.json", "-o", str(tmp_path / "a.png"),
              f"{flag}={value}")
    assert run.returncode == 2 and flag in run.stderr and "Traceback" not in run.stderr
    assert not (tmp_path / "a.png").exists()
