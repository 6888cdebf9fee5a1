"""The CLI checks its outputs before rendering, never writes over its input, and never loses
a finished image to a failed write."""
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from core.__main__ import main
from core_helpers import ROOT

SCENE = {"format": "whitted-scene", "version": 1,
         "camera": {"eye": [0, -5, 1], "target": [0, 0, 0], "width": 8, "height": 6},
         "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1}],
         "lights": [{"type": "point", "position": [0, -3, 3]}]}


def scene_file(path):
    path.write_text(json.dumps(SCENE))
    return path


def cli(*args):
    return subprocess.run([sys.executable, "-m", "core", "render", *map(str, args), "--quiet"],
                          cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_a_scene_named_like_its_output_is_not_overwritten(tmp_path):
    scene = scene_file(tmp_path / "s.png")
    before = scene.read_bytes()
    run = cli(scene, "-o", scene)
    assert run.returncode == 2 and "refusing to write over it" in run.stderr
    assert scene.read_bytes() == before


def test_an_output_linked_to_the_scene_is_refused(tmp_path):
    scene = scene_file(tmp_path / "s.json")
    os.link(scene, tmp_path / "hard.png")
    (tmp_path / "soft.npy").symlink_to(scene)
    for out in ("hard.png", "soft.npy"):
        assert main(["render", str(scene), "-o", str(tmp_path / out), "--quiet"]) == 2
    assert json.loads(scene.read_text()) == SCENE


@pytest.mark.parametrize("output, message", [
    ("folder", "is a folder"),
    ("out.jpg", "unknown image type '.jpg'"),
    ("a_file/out.png", "is not a folder"),
    ("locked/out.png", "cannot write in"),
])
def test_bad_outputs_are_refused_before_rendering(tmp_path, capsys, output, message):
    (tmp_path / "folder").mkdir()
    (tmp_path / "a_file").write_text("")
    (tmp_path / "locked").mkdir(mode=0o500)
    if output.startswith("locked") and os.access(tmp_path / "locked", os.W_OK):
        pytest.skip("running as root: permissions do not stop writes")
    scene = scene_file(tmp_path / "s.json")
    assert main(["render", str(scene), "-o", str(tmp_path / output)]) == 2
    err = capsys.readouterr().err
    assert message in err and "%" not in err       # no progress bar: nothing was rendered


def test_linear_output_is_checked_too(tmp_path, capsys):
    scene = scene_file(tmp_path / "s.json")
    out = tmp_path / "o.png"
    assert main(["render", str(scene), "-o", str(out), "--linear", str(tmp_path), "--quiet"]) == 2
    assert main(["render", str(scene), "-o", str(out), "--linear", str(out), "--quiet"]) == 2
    assert main(["render", str(scene), "-o", str(tmp_path / "a.npy"), "--linear",
                 str(tmp_path / "a.npy"), "--quiet"]) == 2
    assert not out.exists() and not (tmp_path / "a.npy").exists()


def test_a_failed_write_keeps_the_old_file_and_rescues_the_image(tmp_path, capsys,
                                                                  monkeypatch):
    scene = scene_file(tmp_path / "s.json")
    out = tmp_path / "o.png"
    out.write_bytes(b"old")
    import core.scene.image

    def full_disk(*_):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(core.scene.image.os, "replace", full_disk)
    assert main(["render", str(scene), "-o", str(out), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"error: {out}: cannot be written (No space left on device); the image was " \
           f"saved to " in err
    rescued = err.split("saved to ")[1].split(" instead")[0]
    assert np.load(rescued).shape == (6, 8, 4)
    os.unlink(rescued)
    assert out.read_bytes() == b"old"                           # the old file is whole
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".part")] == []


def test_writes_replace_the_target_whole(tmp_path):
    scene = scene_file(tmp_path / "s.json")
    out = tmp_path / "deep" / "er" / "o.npy"
    assert main(["render", str(scene), "-o", str(out), "--quiet"]) == 0
    assert np.load(out).shape == (6, 8, 4)
    assert sorted(p.name for p in out.parent.iterdir()) == ["o.npy"]
