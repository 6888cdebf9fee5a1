"""The engine inside Blender: registration, the render result, borders, passes, errors, Esc."""
import time

import numpy as np
import pytest

from blender_helpers import (add_camera, add_light, add_plane, add_sphere, bpy, node_material,
                      render_pixels, set_use_nodes)


@pytest.fixture
def lit(scene):
    add_plane(8.0, material=node_material("floor", Color=(0.8, 0.8, 0.8, 1)))
    add_sphere((0, 0, 1), 1.0, node_material("ball", Color=(0.8, 0.3, 0.2, 1)), 24, 12)
    add_light(scene, "SUN", (0, 0, 5), 3.0, target=(0.3, 0.2, 0), angle=0.0)
    add_camera(scene, (0, -6, 3), (0, 0, 0.8))
    return scene


def last_stats():
    from whitted.addon import engine
    return engine.LAST_STATS


def test_registered_engine_settings_and_panels(scene):
    engine_cls = next(c for c in bpy.types.RenderEngine.__subclasses__()
                      if getattr(c, "bl_idname", None) == "WHITTED")
    assert engine_cls.bl_label == "Whitted" and engine_cls.bl_use_shading_nodes_custom is False
    settings = scene.whitted
    assert (settings.samples, settings.max_depth) == (4, 8)
    assert "WHITTED" in bpy.types.DATA_PT_lens.COMPAT_ENGINES
    assert "WHITTED" in bpy.types.RENDER_PT_format.COMPAT_ENGINES
    light_panels = [p for p in bpy.types.Panel.__subclasses__()
                    if getattr(p, "bl_context", "") == "data" and "light" in p.__name__.lower()
                    and "WHITTED" in getattr(p, "COMPAT_ENGINES", ())]
    material_panels = [p for p in bpy.types.Panel.__subclasses__()
                       if getattr(p, "bl_context", "") == "material"
                       and "WHITTED" in getattr(p, "COMPAT_ENGINES", ())]
    world_panels = [p for p in bpy.types.Panel.__subclasses__()
                    if getattr(p, "bl_context", "") == "world"
                    and "WHITTED" in getattr(p, "COMPAT_ENGINES", ())]
    assert light_panels and material_panels and world_panels
    assert hasattr(bpy.types, "WHITTED_PT_sampling") and hasattr(bpy.types, "WHITTED_PT_light_paths")


def test_render_fills_the_image_and_reports_stats(lit, tmp_path):
    lit.whitted.samples = 2
    image = render_pixels(lit, tmp_path)
    assert image.shape == (48, 48, 4)
    assert np.all(np.isfinite(image)) and image[..., :3].max() > 0.1
    assert np.all(image[..., 3] == 1.0)          # no transparent film: opaque like Cycles
    stats = last_stats()
    assert stats["rays"]["camera"] == 48 * 48 * 2 and stats["rays"]["shadow"] > 0
    assert stats["objects"] == 2 and stats["warnings"] == []
    assert stats["effect_seconds"]["camera"] > 0 and stats["effect_seconds"]["shadows"] > 0


def test_transparent_film_keeps_alpha(lit, tmp_path):
    lit.render.film_transparent = True
    alpha = render_pixels(lit, tmp_path)[..., 3]
    assert alpha.min() == 0.0 and alpha.max() == 1.0      # sky is see-through


def test_render_threads_setting_is_honoured(lit, tmp_path):
    lit.render.threads_mode = "FIXED"
    lit.render.threads = 1
    render_pixels(lit, tmp_path)
    assert last_stats()["threads"] == 1


def test_resolution_percentage(lit, tmp_path):
    lit.render.resolution_x, lit.render.resolution_y = 80, 60
    lit.render.resolution_percentage = 50
    assert render_pixels(lit, tmp_path).shape == (30, 40, 4)


@pytest.mark.parametrize("crop", [False, True])
def test_border_render_matches_the_full_render(lit, tmp_path, crop):
    lit.render.resolution_x, lit.render.resolution_y = 64, 48
    full = render_pixels(lit, tmp_path, "full")
    r = lit.render
    r.use_border, r.use_crop_to_border = True, crop
    r.border_min_x, r.border_max_x, r.border_min_y, r.border_max_y = 0.25, 0.75, 0.125, 0.5
    part = render_pixels(lit, tmp_path, "border")
    # Blender's y runs up: rows 6..24 from the bottom are rows 24..42 from the top.
    rows, cols = slice(48 - 24, 48 - 6), slice(16, 48)
    assert last_stats()["rays"]["camera"] == 32 * 18 * lit.whitted.samples
    if crop:
        assert part.shape == (18, 32, 4)
        assert np.allclose(part, full[rows, cols], atol=1e-6)
    else:
        assert part.shape == full.shape
        assert np.allclose(part[rows, cols], full[rows, cols], atol=1e-6)
        outside = np.ones(full.shape[:2], bool)
        outside[rows, cols] = False
        assert np.all(part[outside] == 0.0)


def test_empty_scene_renders_the_world(scene, tmp_path):
    add_camera(scene, (0, -5, 0), (0, 0, 0))
    world = bpy.data.worlds.new("w")
    set_use_nodes(world)
    world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.1, 0.2, 0.3, 1)
    scene.world = world
    image = render_pixels(scene, tmp_path)
    assert np.allclose(image[..., :3], (0.1, 0.2, 0.3), atol=1e-6)


def test_unsupported_node_is_a_warning_not_a_failure(lit, tmp_path, capfd):
    toon = node_material("cartoon", "ShaderNodeBsdfToon")
    lit.objects["Sphere"].data.materials[0] = toon
    image = render_pixels(lit, tmp_path)
    assert image[..., :3].max() > 0.1
    warnings = last_stats()["warnings"]
    assert len(warnings) == 1 and "'cartoon'" in warnings[0] and "ShaderNodeBsdfToon" in warnings[0]
    assert "Whitted: material 'cartoon'" in capfd.readouterr().out


def test_scene_errors_reach_the_user_as_a_report(lit, tmp_path):
    lit.objects["Plane"].data.vertices[0].co = (float("nan"), 0.0, 0.0)
    with pytest.raises(RuntimeError, match="Whitted: object 'Plane'.*non-finite"):
        render_pixels(lit, tmp_path)


@pytest.fixture
def pass_buffers(monkeypatch):
    """Every pass the engine writes, as Blender's pass buffer holds it afterwards."""
    from whitted.addon.result import RowWriter
    held = {}
    original = RowWriter._write_pass

    def write_and_read_back(target, rows):
        original(target, rows)
        flat = np.empty(rows.size, dtype=np.float32)
        target.rect.foreach_get(flat)
        held[target.name] = flat

    monkeypatch.setattr(RowWriter, "_write_pass", staticmethod(write_and_read_back))
    return held


def test_depth_and_normal_passes(lit, tmp_path, pass_buffers):
    layer = bpy.context.view_layer
    layer.use_pass_z = layer.use_pass_normal = True
    render_pixels(lit, tmp_path)
    held = pass_buffers
    depth = held["Depth"].reshape(48, 48)[::-1]
    normal = held["Normal"].reshape(48, 48, 3)[::-1]
    assert depth[0, 0] == pytest.approx(1e10)                  # sky
    assert 3.0 < depth[24, 24] < 6.0                           # the sphere, seen from 6.7 m
    assert np.allclose(np.linalg.norm(normal[40], axis=1), 1.0, atol=1e-3)   # floor
    assert np.allclose(normal[46, 24], (0, 0, 1), atol=1e-3)


def test_passes_are_not_written_unless_the_view_layer_asks(lit, tmp_path, monkeypatch):
    from whitted.addon.result import RowWriter
    written = []
    monkeypatch.setattr(RowWriter, "_write_pass",
                        staticmethod(lambda target, rows: written.append(target.name)))
    render_pixels(lit, tmp_path)
    assert written == []


def test_esc_stops_the_render_within_half_a_second(lit, tmp_path, whitted, monkeypatch):
    # Esc is simulated by patching the engine's own check (subclassing a registered RNA
    # class, the other way, confuses bpy's class registry).
    from whitted.addon.engine import WhittedRenderEngine
    marks = {}

    def escape_pressed(self):
        now = time.perf_counter()
        marks.setdefault("first", now)
        return now - marks["first"] > 0.3      # Esc goes down 0.3 s into the render

    monkeypatch.setattr(WhittedRenderEngine, "escape_pressed", escape_pressed)
    lit.render.resolution_x, lit.render.resolution_y = 640, 480
    lit.whitted.samples = 16
    render_pixels(lit, tmp_path)
    returned = time.perf_counter()
    stats = last_stats()
    assert stats["cancelled"] is True
    # From the moment Esc went down, not from when the engine first noticed it.
    assert returned - (marks["first"] + 0.3) < 0.5


def test_effect_passes_sum_to_combined_and_count_rays(lit, tmp_path, pass_buffers):
    mirror = node_material("mirror", "ShaderNodeBsdfGlossy", Roughness=0.0)
    lit.objects["Sphere"].data.materials[0] = mirror
    lit.whitted.effect_passes = True
    image = render_pixels(lit, tmp_path)
    held = pass_buffers
    parts = [held[f"Whitted {name}"].reshape(48, 48, 3)[::-1]
             for name in ("Direct", "Reflection", "Refraction")]
    assert np.abs(sum(parts) - image[..., :3]).max() <= 1e-5
    assert parts[1].max() > 0 and parts[2].max() == 0        # a mirror, no glass
    from whitted.addon import engine
    rays = sum(engine.LAST_STATS["rays"].values())
    assert held["Whitted Rays"].sum() == pytest.approx(rays)


def test_adaptive_sampling_setting_reaches_the_renderer(lit, tmp_path):
    lit.whitted.samples = 2
    lit.whitted.adaptive_threshold = 0.05
    lit.whitted.max_samples = 32
    render_pixels(lit, tmp_path)
    from whitted.addon import engine
    stats = engine.LAST_STATS
    assert 0 < stats["refined_pixels"] < 48 * 48
    assert 2 < stats["samples_per_pixel"] < 32


def test_preset_sets_the_knobs_and_turns_custom_when_one_is_changed(scene):
    from whitted.core.integrator.presets import PRESETS
    settings = scene.whitted
    assert settings.preset == "CUSTOM"           # the defaults are no preset
    settings.preset = "FINAL"
    assert settings.preset == "FINAL"
    for key, value in PRESETS["final"].items():
        assert getattr(settings, key) == pytest.approx(value, rel=1e-5)
    settings.samples += 1
    assert settings.preset == "CUSTOM"
    settings.preset = "DRAFT"
    assert (settings.samples, settings.max_depth) == (PRESETS["draft"]["samples"],
                                                      PRESETS["draft"]["max_depth"])
    items = settings.bl_rna.properties["preset"].enum_items
    assert [i.identifier for i in items] == ["CUSTOM", "DRAFT", "PREVIEW", "FINAL"]
    # The measured cost from bench/accuracy/study.py (core/integrator/preset_costs.json) is in
    # the tooltip.
    assert "x Final's render time" in items["DRAFT"].description
