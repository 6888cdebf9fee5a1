"""Quality presets and the report of where a render's time went."""
import pytest

import core
from core.integrator.presets import PRESETS
from core.wavefront.stats import EFFECTS, time_split_text
from core_helpers import ROOT, three_spheres


def test_presets_set_their_knobs_and_keep_the_rest():
    base = core.RenderSettings(threads=1, seed=7)
    for name, knobs in PRESETS.items():
        s = core.preset_settings(name, base)
        s.validate()
        assert all(getattr(s, k) == v for k, v in knobs.items())
        assert (s.threads, s.seed) == (1, 7)


def test_presets_grow_in_accuracy_from_draft_to_final():
    draft, preview, final = (core.preset_settings(n) for n in ("draft", "preview", "final"))
    assert draft.samples <= preview.samples <= final.samples
    assert draft.max_depth < preview.max_depth < final.max_depth
    assert draft.cutoff > preview.cutoff > final.cutoff


def test_unknown_preset_is_a_clear_error():
    with pytest.raises(core.SettingsError, match="unknown preset 'best'.*draft, preview, final"):
        core.preset_settings("best")


def test_effect_times_cover_the_tracing_and_name_anti_aliasing():
    scene = three_spheres(48, 36)
    result = core.render(scene, core.RenderSettings(samples=1, adaptive_threshold=0.05,
                                                    max_samples=8, threads=1))
    effects = result.stats["effect_seconds"]
    assert set(effects) == set(EFFECTS)
    # The scene uses every effect but rough reflection.
    assert all(v > 0 for k, v in effects.items() if k != "glossy")
    traced = sum(v for k, v in result.stats["seconds"].items() if k in
                 ("intersect", "shadow", "shade", "spawn"))
    # Effects split the bounces' time (intersect, shadows, shading, spawning) and
    # nothing else.
    assert sum(effects.values()) == pytest.approx(traced, rel=0.05)
    text = time_split_text(result.stats)
    assert text.startswith("by effect: ") and "adaptive" in text and "by stage: " in text


def test_a_diffuse_scene_spends_nothing_on_reflection_or_refraction():
    scene = core.Scene()
    scene.add_plane((0, 0, 0), (0, 0, 1), core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_sphere((0, 0, 1), 1.0, core.Material(diffuse=(0.5, 0.5, 0.5)))
    scene.add_light(core.PointLight(position=(3, -3, 5), power=500))
    scene.camera = core.Camera.look_at((0, -6, 2), (0, 0, 0.5), width=32, height=24)
    effects = core.render(scene, core.RenderSettings(threads=1)).stats["effect_seconds"]
    assert effects["reflection"] == effects["refraction"] == effects["adaptive"] == 0.0
    assert effects["camera"] > 0 and effects["shadows"] > 0


def test_cli_preset_sets_the_knobs_and_flags_override_it(tmp_path, capsys):
    from core.__main__ import main
    out = tmp_path / "p.png"
    assert main(["render", str(ROOT / "scenes" / "three_spheres.json"), "-o", str(out),
                 "--width", "32", "--height", "18", "--preset", "draft", "--samples", "2",
                 "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "camera 1,152" in err            # 32 x 18 x 2: the flag won over draft's 1
    assert "time by effect:" in err
