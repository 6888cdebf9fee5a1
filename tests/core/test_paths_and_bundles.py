"""Every path a command reads or writes goes through core/io/pathcheck.py: an output that is an
input, a FIFO or device where a file is read, a folder where one is written, an over-long
name and a symlink loop are each refused in one line naming the path and the fix; outputs
keep the umask and an existing file's mode."""
import json
import os
import stat
import subprocess
import sys

import numpy as np
import pytest

import core
from core.__main__ import main
from core.io.pathcheck import Output, PathRefused, check_outputs, shown
from core.scene.image import write_atomically, write_image
from core_helpers import ROOT

SCENE = {"format": "whitted-scene", "version": 1,
         "camera": {"eye": [0, -5, 1], "target": [0, 0, 0], "width": 8, "height": 6},
         "materials": {"m": {"diffuse": [0.8, 0.3, 0.2]}},
         "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
         "lights": [{"type": "point", "position": [0, -3, 3]}]}
LONG = "x" * 300


def scene_file(folder, **extra):
    doc = json.loads(json.dumps(SCENE))
    for key, value in extra.items():
        if key == "texture":
            doc["materials"]["m"]["texture"] = {"type": "image", "path": value}
        elif key == "world_texture":
            doc["world"] = {"texture": {"path": value}}
    path = folder / "scene.json"
    path.write_text(json.dumps(doc))
    return path


def image_file(path):
    write_image(np.full((4, 4, 4), 0.5, np.float32), path)
    return path


def render(*args):
    return main(["render", *map(str, args), "--quiet"])


def one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "Traceback" not in err, err
    return lines[0]


# -- an output that is an input ----------------------------------------------------------------
@pytest.mark.parametrize("flag, name", [("-o", "world.png"), ("-o", "tex.png"),
                                        ("--linear", "tex.npy"), ("--linear", "world.npy")])
def test_an_output_that_is_a_texture_is_refused(tmp_path, capsys, flag, name):
    """The world texture as much as a material's, through -o or --linear."""
    for texture in ("tex.png", "world.png"):
        image_file(tmp_path / texture)
    for texture in ("tex.npy", "world.npy"):
        np.save(tmp_path / texture, np.full((2, 2, 3), 0.5, np.float32))
    tex, world = ("tex.npy", "world.npy") if name.endswith(".npy") else ("tex.png", "world.png")
    scene = scene_file(tmp_path, texture=tex, world_texture=world)
    before = (tmp_path / name).read_bytes()
    args = ["-o", tmp_path / "out.png", "--linear", tmp_path / name] if flag == "--linear" \
        else ["-o", tmp_path / name]
    assert render(scene, *args) == 2
    line = one_error_line(capsys)
    what = "the world texture" if name.startswith("world") else "the texture of material 'm'"
    assert f"refusing to write over it; give {flag} another name" in line and what in line
    assert (tmp_path / name).read_bytes() == before


def test_check_outputs_finds_a_hard_link_and_a_symlink_to_an_input(tmp_path):
    source = tmp_path / "in.png"
    source.write_bytes(b"x")
    os.link(source, tmp_path / "hard.png")
    (tmp_path / "soft.png").symlink_to(source)
    for name in ("hard.png", "soft.png"):
        with pytest.raises(PathRefused, match="is the input"):
            check_outputs([Output("-o", str(tmp_path / name), (".png",))],
                          [("a texture", source)])


# -- where a file is read ----------------------------------------------------------------------
@pytest.mark.timeout(60)
def test_a_fifo_as_the_scene_is_refused_without_waiting(tmp_path, capsys):
    os.mkfifo(tmp_path / "scene.json")
    assert render(tmp_path / "scene.json", "-o", tmp_path / "out.png") == 2
    assert "is a FIFO (named pipe), not a regular file; give the scene file" in \
        one_error_line(capsys)


@pytest.mark.timeout(60)
@pytest.mark.parametrize("where", ["texture", "world_texture"])
def test_a_fifo_as_a_texture_is_refused_without_waiting(tmp_path, capsys, where):
    os.mkfifo(tmp_path / "pipe.png")
    scene = scene_file(tmp_path, **{where: "pipe.png"})
    assert render(scene, "-o", tmp_path / "out.png") == 2
    assert "'pipe.png' is a FIFO (named pipe), not an image file" in \
        capsys.readouterr().err
    assert not (tmp_path / "out.png").exists()


@pytest.mark.timeout(60)
def test_a_device_as_a_texture_is_refused(tmp_path, capsys):
    scene = scene_file(tmp_path, texture="/dev/zero")
    assert render(scene, "-o", tmp_path / "out.png", "--allow-outside-paths") == 2
    assert "'/dev/zero' is a character device, not an image file" in capsys.readouterr().err


# -- where a file is written -------------------------------------------------------------------
@pytest.mark.parametrize("output, message", [
    ("adir.png", "adir.png: is a folder; give a file name ending in .png or .npy"),
    ("out.png/", "ends in '/', which names a folder; give -o a file name"),
    ("/dev/null.png", None),
])
def test_a_folder_where_an_image_is_written_is_refused(tmp_path, capsys, output, message):
    (tmp_path / "adir.png").mkdir()
    scene = scene_file(tmp_path)
    target = output if output.startswith("/") else f"{tmp_path}/{output}"
    if message is None:                             # /dev is a folder, but not ours to write in
        if os.access("/dev", os.W_OK):
            pytest.skip("running as root: /dev is writable")
        message = "cannot write in /dev"
    assert render(scene, "-o", target) == 2
    assert message in one_error_line(capsys)


def test_a_device_as_an_output_is_refused(tmp_path):
    with pytest.raises(PathRefused, match="is a character device, not a regular file"):
        check_outputs([Output("-o", "/dev/null", (".png", ""))], [])


# -- names and loops ---------------------------------------------------------------------------
def test_over_long_names_are_one_clear_error(tmp_path, capsys):
    scene = scene_file(tmp_path)
    for args in ([tmp_path / f"{LONG}.json", "-o", tmp_path / "out.png"],
                 [scene, "-o", tmp_path / f"{LONG}.png"],
                 [scene, "-o", tmp_path / ("d/" * 2100 + "out.png")]):
        assert render(*args) == 2
        line = one_error_line(capsys)
        assert "a file system takes; give a shorter one" in line
        assert len(line) < 400                       # the path itself is cut short
    scene = scene_file(tmp_path, texture=f"{LONG}.png")
    assert render(scene, "-o", tmp_path / "out.png") == 2
    assert "a file system takes; give a shorter one" in capsys.readouterr().err


def test_symlink_loops_are_one_clear_error(tmp_path, capsys):
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    scene = scene_file(tmp_path)
    for args in ([tmp_path / "loop", "-o", tmp_path / "out.png"],
                 [scene, "-o", tmp_path / "loop" / "out.png"]):
        assert render(*args) == 2
        assert "a symlink on the path loops back on itself" in one_error_line(capsys)
    for where in ("texture", "world_texture"):
        scene = scene_file(tmp_path, **{where: "loop/t.png"})
        assert render(scene, "-o", tmp_path / "out.png") == 2
        err = capsys.readouterr().err
        assert "a symlink on the path loops back on itself" in err and "Traceback" not in err


def test_a_name_with_control_characters_is_shown_escaped():
    assert shown("a\x1b[2Jb\nc.png") == "a\\x1b[2Jb\\nc.png"


def test_a_path_that_is_not_text_is_refused(tmp_path, capsys):
    assert render(tmp_path / "\ud800.json", "-o", tmp_path / "out.png") == 2
    assert "is not text a file name can hold" in one_error_line(capsys)


# -- modes -------------------------------------------------------------------------------------
@pytest.fixture
def umask_027():
    old = os.umask(0o027)
    yield 0o027
    os.umask(old)


def test_a_new_output_gets_the_umask_and_an_old_one_keeps_its_mode(tmp_path, umask_027):
    image = np.zeros((2, 2, 4), np.float32)
    fresh = write_image(image, tmp_path / "new.png")
    assert stat.S_IMODE(fresh.stat().st_mode) == 0o666 & ~umask_027
    old = tmp_path / "old.png"
    old.write_bytes(b"old")
    old.chmod(0o644)
    write_image(image, old)
    assert stat.S_IMODE(old.stat().st_mode) == 0o644
    assert old.read_bytes() != b"old"


def test_cli_outputs_and_bundle_members_keep_the_umask(tmp_path):
    scene = scene_file(tmp_path)
    code = ("import os, sys; os.umask(0o022); from core.__main__ import main; "
            f"sys.exit(main(['render', {str(scene)!r}, '-o', {str(tmp_path / 'o.png')!r}, "
            f"'--linear', {str(tmp_path / 'o.npy')!r}, '--quiet']))")
    run = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    for name in ("o.png", "o.npy"):
        assert stat.S_IMODE((tmp_path / name).stat().st_mode) == 0o644, name
    old = os.umask(0o022)
    try:
        folder = core.save_bundle(core.load_scene(scene), tmp_path / "b.whitted")
    finally:
        os.umask(old)
    for member in ("bundle.json", "scene.json", "arrays.npz"):
        assert stat.S_IMODE((folder / member).stat().st_mode) == 0o644, member


def test_a_long_target_name_still_fits_its_temporary_name(tmp_path):
    target = tmp_path / ("y" * 250 + ".npy")
    write_atomically(target, lambda stream: stream.write(b"data"))
    assert target.read_bytes() == b"data"
