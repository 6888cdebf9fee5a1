"""core.integrator.progressive: the viewport's refinement levels and its restartable render thread."""
import copy
import threading
import time
from dataclasses import replace

import numpy as np
import pytest

import core
from core.integrator.progressive import (HALF_MAX, ProgressiveRenderer, level_camera, levels,
                              texture_pixels)


def small_scene(width=32, height=24):
    scene = core.Scene()
    clay = scene.add_material(core.Material(diffuse=(0.8, 0.3, 0.2)))
    scene.add_sphere(center=(0, 0, 1), radius=1.0, material=clay)
    scene.add_plane(point=(0, 0, 0), normal=(0, 0, 1), material=clay)
    scene.add_light(core.PointLight(position=(3, -3, 5), power=800.0))
    scene.camera = core.Camera.look_at(eye=(0, -6, 2), target=(0, 0, 1), width=width,
                                       height=height)
    return scene


def wait_for(predicate, seconds=600.0):
    end = time.perf_counter() + seconds
    while not predicate():
        assert time.perf_counter() < end, "timed out"
        time.sleep(0.01)


def test_levels_halve_the_divider_then_refine_adaptively():
    base = core.RenderSettings(max_depth=10, cutoff=1e-3, area_samples=8, glossy_samples=4,
                               world_samples=8)
    plan = levels(base, start_divider=8, samples=16)
    assert [lv.divider for lv in plan] == [8, 4, 2, 1, 1]
    assert all(lv.settings.samples == 1 for lv in plan)
    assert [lv.settings.adaptive_threshold > 0 for lv in plan] == [False] * 4 + [True]
    assert plan[-1].settings.max_samples == 16
    # Quick levels first (one ray a light, the world's light and a lobe, Draft's depth and
    # cutoff); the last has the scene's knobs.
    assert [lv.quick for lv in plan] == [True] * 4 + [False]
    draft = core.preset_settings("draft")
    assert all((lv.settings.area_samples, lv.settings.glossy_samples,
                lv.settings.world_samples, lv.settings.max_depth,
                lv.settings.cutoff) == (1, 1, 1, draft.max_depth, draft.cutoff)
               for lv in plan[:-1])
    assert plan[-1].settings == replace(base, samples=1, adaptive_threshold=0.02,
                                        max_samples=16)
    shallow = levels(core.RenderSettings(max_depth=2, cutoff=0.5), 2, 1)[0].settings
    assert (shallow.max_depth, shallow.cutoff) == (2, 0.5)     # never deeper than asked
    assert "quick" in plan[0].label
    assert "adaptive up to 16 samples" in plan[-1].label
    # Without anti-aliasing the full-resolution level is the last, with every knob.
    single = levels(base, 4, 1)
    assert [(lv.divider, lv.quick) for lv in single] == [(4, True), (2, True), (1, False)]
    assert single[-1].settings == replace(base, samples=1, adaptive_threshold=0.0)
    assert [lv.divider for lv in levels(core.RenderSettings(), 1, 1)] == [1]
    with pytest.raises(core.SettingsError):
        levels(core.RenderSettings(), 0, 4)


def test_each_level_is_the_final_render_with_that_levels_settings():
    scene = small_scene()
    plan = levels(core.RenderSettings(threads=1), start_divider=4, samples=4)
    renderer = ProgressiveRenderer()
    try:
        renderer.submit(scene, scene.camera, plan)
        wait_for(lambda: len(renderer.levels_done) == len(plan))
        frame, _ = renderer.buffer.latest()
    finally:
        renderer.close()
    assert frame.final and frame.level == len(plan) - 1
    assert frame.display is None               # texture pixels only when asked for
    reference = copy.copy(scene)
    reference.camera = level_camera(scene.camera, 1)
    expected = core.render(reference, plan[-1].settings).image
    assert np.array_equal(frame.image, expected)


class GatedRender:
    """A render function that waits, chunk by chunk, until the test lets it go on."""

    def __init__(self):
        self.calls = []
        self.go = threading.Event()

    def __call__(self, scene, settings, cancel, **reuse):
        self.calls.append(scene.camera.width)
        while not self.go.is_set():
            if cancel():
                return core.RenderResult(np.zeros((1, 1, 4), np.float32), {"cancelled": True})
            time.sleep(0.005)
        image = np.zeros((scene.camera.height, scene.camera.width, 4), np.float32)
        return core.RenderResult(image, {"cancelled": False})


def test_a_change_restarts_from_the_coarsest_level_within_one_chunk():
    scene = small_scene(64, 32)
    plan = levels(core.RenderSettings(), start_divider=4, samples=1)
    gate = GatedRender()
    renderer = ProgressiveRenderer(render_fn=gate)
    try:
        renderer.submit(scene, scene.camera, plan)
        wait_for(lambda: len(gate.calls) == 1)
        second = renderer.submit(scene, scene.camera, plan)       # the change
        wait_for(lambda: len(gate.calls) == 2)
        assert gate.calls == [16, 16]         # the level in flight gave up, level 0 again
        gate.go.set()
        wait_for(lambda: len(renderer.levels_done) == len(plan))
        assert renderer.levels_done == [(second, i) for i in range(len(plan))]
    finally:
        renderer.close()
    assert not renderer.alive


def test_close_stops_an_idle_and_a_busy_thread():
    idle = ProgressiveRenderer()
    idle.close()
    assert not idle.alive
    gate = GatedRender()
    busy = ProgressiveRenderer(render_fn=gate)
    scene = small_scene()
    busy.submit(scene, scene.camera, levels(core.RenderSettings(), 2, 1))
    wait_for(lambda: gate.calls)
    busy.close()
    assert not busy.alive


def test_a_failing_render_is_reported_in_the_buffer_not_lost():
    def broken(scene, settings, cancel, **reuse):
        raise core.SceneError("no good")
    notified = []
    renderer = ProgressiveRenderer(notify=lambda: notified.append(1), render_fn=broken)
    scene = small_scene()
    try:
        renderer.submit(scene, scene.camera, levels(core.RenderSettings(), 1, 1))
        wait_for(lambda: renderer.buffer.error)
    finally:
        renderer.close()
    assert "no good" in renderer.buffer.error and notified
    with pytest.raises(core.SceneError):
        renderer.submit("not a scene", scene.camera, [])


def test_frames_carry_their_texture_pixels_when_asked():
    """The drawing thread only uploads: the flip to GL's rows, the clamp below half-float
    overflow and the opaque alpha are made on the render thread."""
    scene = small_scene()
    plan = levels(core.RenderSettings(threads=1), start_divider=2, samples=1)
    renderer = ProgressiveRenderer()
    try:
        renderer.submit(scene, scene.camera, plan, opaque=True)
        wait_for(lambda: len(renderer.levels_done) == len(plan))
        frame, _ = renderer.buffer.latest()
    finally:
        renderer.close()
    height, width = frame.image.shape[:2]
    pixels = frame.display.reshape(height, width, 4)
    assert frame.display.dtype == np.float32 and frame.display.flags.c_contiguous
    assert np.array_equal(pixels[..., :3], np.clip(frame.image[::-1, :, :3], 0, HALF_MAX))
    assert (pixels[..., 3] == 1.0).all()
    bright = np.full((1, 2, 4), np.inf, np.float32)
    bright[0, 1] = np.nan
    assert texture_pixels(bright, opaque=False).tolist() == [HALF_MAX] * 4 + [0.0] * 4


def test_the_levels_of_one_change_share_one_bvh():
    """The BVH is built once per change, not once per level (embreex builds it holding
    the GIL, so each build also stalled Blender's UI), and reusing it changes no pixel."""
    scene = small_scene()
    plan = levels(core.RenderSettings(threads=1), start_divider=4, samples=4)
    geometries = each_level(scene, plan, lambda result: result.geometry)
    assert len(geometries) == len(plan) and geometries[0] is not None
    assert all(g is geometries[0] for g in geometries)
    reused = core.render(scene, plan[-1].settings, geometry=geometries[0],
                         keep_geometry=True)
    fresh = core.render(scene, plan[-1].settings)
    assert reused.geometry is geometries[0]
    assert fresh.geometry is None                  # not kept unless asked for
    assert np.array_equal(reused.image, fresh.image)
    # Not for another ray offset: then it is built anew.
    other = replace(plan[-1].settings, offset_epsilon=1e-3)
    assert core.render(scene, other, geometry=geometries[0],
                       keep_geometry=True).geometry is not geometries[0]


def test_quick_levels_trace_no_error_probes_and_the_last_level_does():
    scene = small_scene()
    plan = levels(core.RenderSettings(threads=1), start_divider=4, samples=1)
    probes = each_level(scene, plan, lambda result: result.stats["error_probes"]["samples"])
    assert [level.quick for level in plan] == [True, True, False]
    assert probes[:2] == [0, 0] and probes[2] > 0


def each_level(scene, plan, read) -> list:
    """read(result) of each level of `plan`, rendered by a ProgressiveRenderer in order."""
    seen = []

    def spy(scene, settings, cancel, **reuse):
        result = core.render(scene, settings, cancel=cancel, **reuse)
        seen.append(read(result))
        return result

    renderer = ProgressiveRenderer(render_fn=spy)
    try:
        renderer.submit(scene, scene.camera, plan)
        wait_for(lambda: len(renderer.levels_done) == len(plan))
    finally:
        renderer.close()
    return seen
