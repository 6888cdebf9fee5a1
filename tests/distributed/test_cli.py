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
