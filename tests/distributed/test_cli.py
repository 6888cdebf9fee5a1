"""`python -m core distributed`: the same PNG as `python -m core render`, clear errors."""
import shutil
import subprocess
import sys

import pytest

from core.__main__ import main
from helpers import ROOT, assert_pngs_equal_serial, write_frames

SCENE = str(ROOT / "scenes" / "three_spheres.json")
SIZE = ["--width", "240", "--height", "136"]


def run_core(*args, timeout=240):
    return subprocess.run([sys.executable, "-m", "core", *args], cwd=ROOT, capture_output=True,
                          text=True, timeout=timeout)


def test_tiles_on_local_workers_give_the_render_commands_png_byte_for_byte(tmp_path):
    tiled = run_core("distributed", SCENE, "--local-workers", "2", "--tiles", "4x4", *SIZE,
                     "--adaptive", "0.05", "--max-samples", "8", "--balance",
                     "-o", str(tmp_path / "tiles.png"))
    assert tiled.returncode == 0, tiled.stderr[-3000:]
    assert "16 tiles on 2 worker(s)" in tiled.stderr and "draft pass" in tiled.stderr
    serial = run_core("render", SCENE, *SIZE, "--adaptive", "0.05", "--max-samples", "8",
                      "--quiet", "-o", str(tmp_path / "serial.png"))
    assert serial.returncode == 0, serial.stderr[-3000:]
    assert (tmp_path / "tiles.png").read_bytes() == (tmp_path / "serial.png").read_bytes()


def test_tiles_on_an_existing_cluster_and_in_process_give_the_same_png(cluster, tmp_path):
    address = cluster.client.scheduler.address
    small = ["--width", "96", "--height", "64", "--tiles", "3x2"]
    for where in (["--scheduler", address], ["--in-process"]):
        run = run_core("distributed", SCENE, *small, *where, "--quiet",
                       "-o", str(tmp_path / f"{where[0][2:]}.png"))
        assert run.returncode == 0, run.stderr[-3000:]
    serial = run_core("render", SCENE, "--width", "96", "--height", "64", "--quiet",
                      "-o", str(tmp_path / "serial.png"))
    assert serial.returncode == 0, serial.stderr[-3000:]
    expected = (tmp_path / "serial.png").read_bytes()
    assert (tmp_path / "scheduler.png").read_bytes() == expected
    assert (tmp_path / "in-process.png").read_bytes() == expected


def test_frames_on_local_workers_are_named_by_frame_and_equal_serial(tmp_path):
    bundles = write_frames(tmp_path / "bundles", 3)
    run = run_core("distributed", "--frames", str(tmp_path / "bundles" / "frame_*.whitted"),
                   "--local-workers", "2", "-o", str(tmp_path / "out" / "f_####.png"))
    assert run.returncode == 0, run.stderr[-3000:]
    assert "3 frame(s) on 2 worker(s)" in run.stderr
    assert_pngs_equal_serial(bundles, tmp_path / "out", "f_{frame:04d}.png")


@pytest.mark.parametrize("args, message", [
    (["--tiles", "0x3", "--in-process"], "tiles must be at least 1x1"),
    (["--tiles", "4x4", "--in-process", "--width", "3"], "do not fit a 3x136 image"),
    (["--tile-size", "0", "--in-process"], "at least 1 pixel"),
    (["--tiles", "2x2", "--scheduler", "tcp://127.0.0.1:9", "--timeout", "2"],
     "cannot reach the Dask scheduler at tcp://127.0.0.1:9"),
])
def test_bad_tile_arguments_give_a_clear_error(args, message, tmp_path, capsys):
    assert main(["distributed", SCENE, *SIZE, *args, "-o", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and message in err and "Traceback" not in err


def test_bad_frame_arguments_give_a_clear_error(tmp_path, capsys):
    assert main(["distributed", "--frames", str(tmp_path / "none_*"), "--in-process",
                 "-o", str(tmp_path / "f_####.png")]) == 2
    assert "no bundle folder matches" in capsys.readouterr().err
    assert main(["distributed", "--frames", str(tmp_path / "*"), "--samples", "4",
                 "--in-process", "-o", "x.png"]) == 2
    assert "--samples applies to tiles only" in capsys.readouterr().err


def test_a_worker_with_another_core_is_refused_before_any_task(tmp_path):
    """A worker machine with a different checkout: its core's source hash differs."""
    from distributed import LocalCluster

    shutil.copytree(ROOT / "core", tmp_path / "core", ignore=shutil.ignore_patterns("__pycache__"))
    with open(tmp_path / "core" / "integrator" / "render.py", "a") as f:
        f.write("\n# an edit that only this worker has\n")
    with LocalCluster(n_workers=0, host="127.0.0.1", dashboard_address=None) as scheduler:
        worker = subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", scheduler.scheduler_address,
             "--nthreads", "1", "--host", "127.0.0.1", "--dashboard-address", "127.0.0.1:0"],
            cwd=tmp_path,
            env={"PATH": "/usr/bin:/bin", "PYTHONPATH": str(tmp_path)},
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            result = run_core("distributed", SCENE, "--scheduler", scheduler.scheduler_address,
                              "--tiles", "2x2", "-o", str(tmp_path / "x.png"), timeout=120)
        finally:
            worker.terminate()
            worker.wait(timeout=30)
    assert result.returncode == 2, result.stderr[-3000:]
    assert "workers do not run the same renderer" in result.stderr
    assert "core: client " in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "x.png").exists()


# -- the render command's argument and output checks -------------------------------------------
def textured_scene(folder):
    """A scene file with a material texture (tex.png) and a world texture (sky.npy)."""
    import json

    import numpy as np

    from core.scene.image import write_image
    write_image(np.full((4, 4, 4), 0.5, np.float32), folder / "tex.png")
    np.save(folder / "sky.npy", np.full((2, 4, 3), 0.25, np.float32))
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -5, 1], "target": [0, 0, 0], "width": 8, "height": 6},
           "materials": {"m": {"texture": {"type": "image", "path": "tex.png"}}},
           "world": {"texture": {"path": "sky.npy"}},
           "objects": [{"type": "sphere", "center": [0, 0, 0], "radius": 1, "material": "m"}],
           "lights": [{"type": "point", "position": [0, -3, 3]}]}
    (folder / "s.png").write_text(json.dumps(doc))      # a scene file named like an image
    return folder / "s.png"


@pytest.mark.parametrize("args, message", [
    (["-o", "{d}/s.png"], "is the input {d}/s.png (the scene file); refusing to write over it"),
    (["-o", "{d}/tex.png"], "(the texture of material 'm'); refusing to write over it"),
    (["-o", "{d}/o.png", "--linear", "{d}/sky.npy"], "(the world texture); refusing to write"),
    (["-o", "{d}/o.png", "--passes", "{d}/tex.png"], "--passes {d}/tex.png: the pass file is "
                                                     "written as .npz"),
    (["-o", "/proc/x.png"], "/proc/x.png: cannot write in /proc"),
    (["-o", "{d}/adir.png"], "adir.png: is a folder; give a file name ending in .png or .npy"),
    (["-o", "{d}/o.png", "--passes", "{d}/adir.npz"], "adir.npz: is a folder; give a file name "
                                                      "ending in .npz"),
    (["-o", "{d}/o.png", "--linear", "{d}/l.png"], "--linear {d}/l.png: the linear image is "
                                                   "written as .npy"),
    (["-o", "{d}/o.npy", "--linear", "{d}/o.npy"], "given as both -o and --linear"),
    (["-o", "{d}/loop/o.png"], "a symlink on the path loops back on itself"),
    (["-o", "{d}/" + "x" * 300 + ".png"], "more than the 255 a file system takes"),
    (["-o", "{d}/o.png", "--timeout", "nan"], "--timeout must be a finite number of seconds"),
    (["-o", "{d}/o.png", "--timeout", "inf"], "--timeout must be a finite number of seconds"),
    (["-o", "{d}/o.png", "--timeout", "0"], "--timeout must be a finite number of seconds"),
    (["-o", "{d}/o.png", "--width", "0"], "camera: width: must be >= 1, got 0"),
    (["-o", "{d}/o.png", "--scheduler", ""], "--scheduler needs an address"),
])
def test_distributed_checks_arguments_and_outputs_as_render_does(tmp_path, capsys, args, message):
    scene = textured_scene(tmp_path)
    (tmp_path / "adir.png").mkdir()
    (tmp_path / "adir.npz").mkdir()
    (tmp_path / "loop").symlink_to(tmp_path / "loop")
    before = {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()}
    where = [] if "--scheduler" in args else ["--in-process"]
    argv = [a.format(d=tmp_path) for a in args]
    assert main(["distributed", str(scene), "--tiles", "2x1", *where, "--quiet", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "Traceback" not in err
    assert message.format(d=tmp_path) in err, err
    assert {p.name: p.read_bytes() for p in tmp_path.iterdir() if p.is_file()} == before


def test_distributed_refuses_a_fifo_as_its_scene(tmp_path, capsys):
    import os
    os.mkfifo(tmp_path / "s.json")
    assert main(["distributed", str(tmp_path / "s.json"), "--tiles", "2x1", "--in-process",
                 "-o", str(tmp_path / "o.png")]) == 2
    assert "is a FIFO (named pipe), not a regular file" in capsys.readouterr().err


def test_frame_outputs_are_checked_against_every_bundle_and_each_other(tmp_path, capsys):
    bundles = write_frames(tmp_path / "bundles", 2, 8, 6)
    pattern = str(tmp_path / "bundles" / "frame_*.whitted")
    before = {p: p.read_bytes() for b in bundles for p in b.rglob("*") if p.is_file()}
    member = str(tmp_path / "bundles" / "frame_####.whitted" / "arrays.npz")
    assert main(["distributed", "--frames", pattern, "--in-process", "--quiet",
                 "-o", str(tmp_path / "f_####.png"), "--passes", member]) == 2
    err = capsys.readouterr().err
    assert "(a file of the bundle" in err and "refusing to write over it" in err, err
    assert {p: p.read_bytes() for b in bundles for p in b.rglob("*") if p.is_file()} == before
    import core
    core.save_bundle(core.load_bundle(bundles[0]), bundles[1], frame=1)   # two frames 1
    assert main(["distributed", "--frames", pattern, "--in-process", "--quiet",
                 "-o", str(tmp_path / "f_####.png")]) == 2
    err = capsys.readouterr().err
    assert "given as both -o (bundle frame_0001.whitted) and -o (bundle frame_0002.whitted)" \
        in err, err
    assert not list(tmp_path.glob("f_*.png"))


def test_a_bad_bundle_is_one_error_line_under_distributed(tmp_path, capsys):
    bundles = write_frames(tmp_path / "bundles", 1, 8, 6)
    (bundles[0] / "bundle.json").write_text('{"format": "whitted-bundle", "version": 1, '
                                            '"frame": [1], "files": {"../x": {}}}')
    assert main(["distributed", "--frames", str(bundles[0]), "--in-process",
                 "-o", str(tmp_path / "o.png")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and "Traceback" not in err
    assert "frame: [1] is not of type" in err and "member '../x' is not allowed" in err


def test_tiles_write_passes_and_linear_whole_with_the_umask(tmp_path):
    import os
    import stat

    import numpy as np
    scene = textured_scene(tmp_path)
    code = ("import os, sys; os.umask(0o022); from core.__main__ import main; "
            "sys.exit(main(sys.argv[1:]))")
    run = subprocess.run([sys.executable, "-c", code, "distributed", str(scene), "--tiles", "2x1",
                          "--in-process", "--quiet", "-o", str(tmp_path / "out" / "o.png"),
                          "--linear", str(tmp_path / "out" / "l.npy"),
                          "--passes", str(tmp_path / "out" / "p.npz")],
                         cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-3000:]
    assert np.load(tmp_path / "out" / "l.npy").shape == (6, 8, 4)
    with np.load(tmp_path / "out" / "p.npz") as passes:
        assert "depth" in passes.files
    assert sorted(os.listdir(tmp_path / "out")) == ["l.npy", "o.png", "p.npz"]   # no .part
    for name in ("l.npy", "o.png", "p.npz"):
        assert stat.S_IMODE((tmp_path / "out" / name).stat().st_mode) == 0o644
