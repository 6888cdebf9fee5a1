"""The budget's time side: rays estimated before tracing, refused over --time-limit or,
without one, over a default ceiling that only absurd requests reach, naming the knob."""
import json
import os
import subprocess
import sys
import time
from dataclasses import replace

import pytest

import core
from core.integrator.calibration import Calibration
from core.integrator.presets import PRESET_NAMES, preset_settings
from core.integrator.time_limit import DEFAULT_CEILING, check_time, estimate_rays
from core.io.scenefile import load_scene_with_settings
from core_helpers import ROOT

BUNDLED = ("three_spheres", "glass_stack", "terrain", "fog_glass")


def many_area_lights(count=1000, width=32, height=24):
    scene = core.Scene()
    m = scene.add_material(core.Material(diffuse=(0.8, 0.3, 0.2)))
    scene.add_sphere((0, 0, 1), 1.0, m)
    scene.add_plane((0, 0, 0), (0, 0, 1), m)
    for i in range(count):
        scene.add_light(core.AreaLight(position=((i % 40) * 0.2 - 4, (i // 40) * 0.2 - 2.5, 4),
                                       size_x=0.1, power=1.0))
    scene.camera = core.Camera.look_at(eye=(0, -5, 1.5), target=(0, 0, 0.5), fov_y=40,
                                       width=width, height=height)
    return scene


def bundled(name, width, height):
    scene, _ = load_scene_with_settings(ROOT / "scenes" / f"{name}.json")
    return replace(scene, camera=scene.camera.with_resolution(width, height))


def test_the_estimate_is_above_what_a_render_traces_but_not_far():
    """An upper estimate (so that the default never refuses what would have been quick),
    within 15x of the rays the bundled scenes really trace with the Final preset (2.8 to
    11.6x measured)."""
    for name in ("three_spheres", "glass_stack", "fog_glass"):
        scene = bundled(name, 40, 24)
        settings = preset_settings("final", core.RenderSettings(threads=1))
        traced = sum(core.render(scene, settings).stats["rays"].values())
        estimated = estimate_rays(scene, settings, 40 * 24).rays
        assert traced <= estimated <= 15 * traced, (name, traced, estimated)


def test_the_estimate_is_close_where_nothing_branches():
    """Diffuse surfaces, area lights: every camera ray hits, and each light sends its
    samples to every point it faces (0.77 of them face them here)."""
    scene = many_area_lights(count=20)
    settings = core.RenderSettings(samples=2, area_samples=8, threads=1)
    rays = core.render(scene, settings).stats["rays"]
    est = estimate_rays(scene, settings, 32 * 24)
    assert est.camera_rays == rays["camera"] == 32 * 24 * 2
    assert 0.6 * est.shadow_rays <= rays["shadow"] <= est.shadow_rays


def test_no_bundled_scene_or_preset_is_refused_at_4k():
    for name in BUNDLED:
        scene = bundled(name, 3840, 2160)
        for preset in PRESET_NAMES:
            check_time(scene, preset_settings(preset), 3840 * 2160,
                       calibration=Calibration())


def test_a_thousand_area_lights_of_4096_samples_are_refused_before_tracing():
    scene = many_area_lights()
    start = time.perf_counter()
    with pytest.raises(core.SettingsError, match=r"estimated .* over the time limit of 60 s.*"
                                                 r"lower area_samples.*--time-limit"):
        core.render(scene, core.RenderSettings(area_samples=4096, time_limit=60))
    # Without a limit, the same lights at 1920x1080 are over the default ceiling.
    big = replace(scene, camera=scene.camera.with_resolution(1920, 1080))
    with pytest.raises(core.SettingsError, match=r"over the default ceiling of 8.0 h.*"
                                                 r"lower area_samples.*give a time limit.*--time-limit"):
        core.render(big, core.RenderSettings(area_samples=4096))
    assert time.perf_counter() - start < 10        # refused, not traced


def test_the_prediction_refuses_before_its_pilot():
    scene = many_area_lights()
    start = time.perf_counter()
    with pytest.raises(core.SettingsError, match="over the time limit"):
        core.predict(scene, core.RenderSettings(area_samples=4096, time_limit=60))
    assert time.perf_counter() - start < 10


def test_the_refusal_names_the_knob_that_dominates():
    spheres, lamps = bundled("three_spheres", 64, 48), many_area_lights()
    cases = {"the resolution": (spheres, core.RenderSettings(), 200_000 * 100_000),
             "samples": (spheres, core.RenderSettings(samples=65536), 640 * 480),
             "the number of lights": (lamps, core.RenderSettings(time_limit=1), 32 * 24),
             "area_samples": (lamps, core.RenderSettings(area_samples=4096, time_limit=1),
                              32 * 24)}
    for knob, (scene, settings, pixels) in cases.items():
        with pytest.raises(core.SettingsError, match=f"lower {knob}"):
            check_time(scene, settings, pixels, calibration=Calibration())


def test_a_render_within_the_limit_renders():
    scene = bundled("three_spheres", 32, 24)
    result = core.render(scene, core.RenderSettings(samples=1, time_limit=60))
    assert result.image.shape == (24, 32, 4)
    assert check_time(scene, core.RenderSettings(samples=1), 32 * 24).seconds(
        Calibration()) < DEFAULT_CEILING


@pytest.mark.parametrize("bad", [-1.0, float("nan"), float("inf"), "abc"])
def test_the_setting_is_checked(bad):
    with pytest.raises(core.SettingsError, match="RenderSettings.time_limit"):
        core.RenderSettings(time_limit=bad).validate()


def cli(*args, cwd):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "core", *args], capture_output=True,
                          text=True, cwd=cwd, env=env, timeout=300)


def lights_file(folder):
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -5, 1.5], "target": [0, 0, 0.5], "width": 32, "height": 24},
           "materials": {"m": {"diffuse": [0.8, 0.3, 0.2]}},
           "objects": [{"type": "sphere", "center": [0, 0, 1], "radius": 1, "material": "m"},
                       {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]}],
           "lights": [{"type": "area", "position": [(i % 40) * 0.2 - 4,
                                                    (i // 40) * 0.2 - 2.5, 4],
                       "size_x": 0.1, "power": 1} for i in range(1000)],
           "render": {"area_samples": 4096}}
    path = folder / "lights.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.parametrize("command", ["render", "distributed"])
def test_the_cli_refuses_in_one_line_and_exits_2(tmp_path, command):
    scene = lights_file(tmp_path)
    extra = ["--in-process", "--tiles", "2x1"] if command == "distributed" else []
    done = cli(command, str(scene), "-o", "out.png", "--time-limit", "60", *extra,
               cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: render would trace about"), lines
    assert "lower area_samples" in lines[0] and "--time-limit" in lines[0]
    assert not (tmp_path / "out.png").exists()


def test_the_cli_takes_the_limit_as_a_positive_number(tmp_path):
    scene = lights_file(tmp_path)
    for bad in ("0", "nan", "-5", "1_0"):
        done = cli("render", str(scene), "-o", "out.png", "--time-limit", bad, cwd=tmp_path)
        assert done.returncode == 2 and "--time-limit" in done.stderr, (bad, done.stderr)
        assert "Traceback" not in done.stderr


def test_distributed_frames_pass_the_limit_to_each_frame(tmp_path):
    bundle = core.save_bundle(many_area_lights(), tmp_path / "frame.whitted",
                              core.RenderSettings(area_samples=4096))
    done = cli("distributed", "--frames", str(bundle), "--in-process", "-o", "out.png",
               "--time-limit", "60", cwd=tmp_path)
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()
    assert lines[-1].startswith("error: render would trace about"), lines
    assert "over the time limit of 60 s" in lines[-1] and "Traceback" not in done.stderr
    assert not (tmp_path / "out.png").exists()
