"""The gallery script's own parts: every scene module is complete, --only finds one or
names the choices, and the side-by-side picture holds both renders under their labels."""
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
pytest.importorskip("bpy", reason="the gallery renders inside the bpy wheel")

from bench.gallery import gallery  # noqa: E402


def test_every_gallery_scene_has_a_title_a_caption_and_a_build():
    modules = gallery.scene_modules()
    assert {"depth_of_field", "environment"} <= set(modules)
    for module in modules.values():
        assert module.TITLE and module.CAPTION and callable(module.build)


def test_only_picks_one_scene_and_names_the_others_when_it_is_unknown():
    assert list(gallery.scene_modules("environment")) == ["environment"]
    with pytest.raises(SystemExit, match="depth_of_field"):
        gallery.scene_modules("no_such_scene")


def test_the_side_by_side_picture_keeps_both_renders_below_the_labels(tmp_path):
    from PIL import Image
    left, right = tmp_path / "l.png", tmp_path / "r.png"
    Image.new("RGB", (40, 20), (255, 0, 0)).save(left)
    Image.new("RGB", (40, 20), (0, 0, 255)).save(right)
    gallery.side_by_side(left, right, ("Whitted 1.0 s", "Cycles 2.0 s"), tmp_path / "both.png")
    both = np.asarray(Image.open(tmp_path / "both.png"))
    assert both.shape == (20 + gallery.LABEL_HEIGHT, 80, 3)
    assert (both[gallery.LABEL_HEIGHT:, :40] == (255, 0, 0)).all()
    assert (both[gallery.LABEL_HEIGHT:, 40:] == (0, 0, 255)).all()
    assert both[:gallery.LABEL_HEIGHT].max() > 200          # the labels' text is drawn
