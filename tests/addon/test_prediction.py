"""Render to a target in Blender (issue 25): Target Error and Time Budget on the final
render, the Sampling panel's prediction and the Whitted Error pass."""
import time

import pytest

from blender_helpers import add_light, bpy, render_pixels
from test_engine import last_stats, lit, pass_buffers  # noqa: F401  (fixtures)


def test_target_error_renders_until_the_estimate_reaches_it(lit, tmp_path):  # noqa: F811
    lit.whitted.target_error = 0.03
    render_pixels(lit, tmp_path)
    stats = last_stats()
    assert stats["target"]["error"] == pytest.approx(0.03)
    assert stats["estimated_rmse"] <= 0.03 and stats["target"]["reached"]
    assert stats["predicted_seconds"] > 0 and stats["predicted_rmse"] is not None


def test_a_budget_shorter_than_one_sample_is_a_report_not_a_traceback(lit, tmp_path):  # noqa: F811
    lit.whitted.time_budget = 1e-6
    with pytest.raises(RuntimeError, match="Whitted: .*time budget.*shorter than one sample"):
        render_pixels(lit, tmp_path)


def absurd(sc):
    """Samples and area samples at the panel's maxima, at 1920x1080: years of tracing."""
    add_light(sc, "AREA", (0, 0, 4), 500.0, size=1.0)
    sc.whitted.samples, sc.whitted.area_samples = 4096, 1024
    sc.render.resolution_x, sc.render.resolution_y = 1920, 1080
    sc.render.resolution_percentage = 100


def test_an_absurd_render_is_refused_with_a_report_before_tracing(lit, tmp_path):  # noqa: F811
    absurd(lit)
    start = time.perf_counter()
    with pytest.raises(RuntimeError, match=r"Whitted: render would trace about .* over the "
                                           r"default ceiling of 8.0 h.*lower samples"):
        render_pixels(lit, tmp_path)
    assert time.perf_counter() - start < 60


def test_the_time_limit_knob_refuses_what_it_does_not_allow(lit, tmp_path):  # noqa: F811
    lit.whitted.time_limit = 1e-4
    with pytest.raises(RuntimeError, match=r"Whitted: render would trace about .* over the "
                                           r"time limit of 0.0001 s.*Time Limit in Blender"):
        render_pixels(lit, tmp_path)
    lit.whitted.time_limit = 60
    render_pixels(lit, tmp_path)


def test_an_absurd_prediction_is_refused_with_a_report(lit):  # noqa: F811
    absurd(lit)
    with pytest.raises(RuntimeError, match=r"Whitted: cannot predict: render would trace"):
        bpy.ops.whitted.predict()


def test_whitted_error_pass_with_the_effect_passes(lit, tmp_path, pass_buffers):  # noqa: F811
    lit.whitted.effect_passes = True
    render_pixels(lit, tmp_path)
    error = pass_buffers["Whitted Error"]
    assert error.size == 48 * 48 and (error >= 0).all() and error.max() > 0
    assert float((error.astype(float) ** 2).mean() ** 0.5) == pytest.approx(
        last_stats()["estimated_rmse"], rel=1e-3)


def test_panel_prediction_follows_samples_and_goes_stale_on_other_knobs(lit):  # noqa: F811
    from whitted.addon import prediction
    assert prediction.current_prediction(lit) is None
    assert bpy.ops.whitted.predict() == {"FINISHED"}
    first = prediction.current_prediction(lit)
    assert first is not None and first.seconds > 0 and first.rmse > 0
    lit.whitted.samples *= 4
    more = prediction.current_prediction(lit)
    assert more.rays["camera"] == pytest.approx(4 * first.rays["camera"])
    assert more.rmse == pytest.approx(first.rmse / 2, rel=0.01)
    lit.render.resolution_x *= 2
    assert prediction.current_prediction(lit).rays["camera"] == pytest.approx(
        8 * first.rays["camera"])
    lit.whitted.max_depth = 2
    assert prediction.current_prediction(lit) is None


def test_an_edit_of_the_scene_makes_the_prediction_stale(lit):  # noqa: F811
    from whitted.addon import prediction
    bpy.ops.whitted.predict()
    assert prediction.current_prediction(lit) is not None
    lit.objects["Plane"].location.z += 0.1
    bpy.context.view_layer.update()
    assert prediction.current_prediction(lit) is None


def test_first_run_calibrates_in_the_background_once(whitted, monkeypatch, tmp_path):
    from whitted.addon import first_run
    monkeypatch.setenv("WHITTED_CACHE", str(tmp_path))
    monkeypatch.delenv("WHITTED_NO_CALIBRATION", raising=False)
    monkeypatch.setitem(first_run.STATE, "thread", None)
    assert first_run.start(background=True) is None          # headless: never
    thread = first_run.start(background=False)
    assert thread is not None and thread.daemon
    thread.join(timeout=300)
    assert first_run.STATE["status"] == "calibrated", first_run.STATE["error"]
    assert (tmp_path / "calibration.json").exists()
    monkeypatch.setitem(first_run.STATE, "thread", None)
    assert first_run.start(background=False) is None         # calibrated: not again
