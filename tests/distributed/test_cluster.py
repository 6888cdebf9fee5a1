"""Frames and tiles on a 2-worker LocalCluster equal the serial render, bit for bit."""
import os
import signal

import core
from core.distributed.jobs import render_bundle, render_frames, render_tiles
from core.distributed.tiles import grid_tiles
from helpers import ADAPTIVE, assert_same_render, three_spheres, write_frames


def test_four_frames_equal_their_serial_renders(cluster, tmp_path):
    bundles = write_frames(tmp_path, 4)
    got = {}
    render_frames(cluster, bundles, {"threads": 1}, passes=True,
                  on_frame=lambda i, frame: got.__setitem__(i, frame))
    assert sorted(got) == [0, 1, 2, 3]
    for i, folder in enumerate(bundles):
        serial = render_bundle(folder, {"threads": 1}, passes=True)
        assert got[i].frame == serial.frame == i + 1
        assert_same_render(got[i].image, got[i].passes, serial.image, serial.passes)
    assert len({frame.worker for frame in got.values()}) == 2      # both workers took part


def test_a_512_frame_in_4x4_tiles_equals_the_serial_render(cluster):
    scene, settings = three_spheres(512, 512), core.RenderSettings(**ADAPTIVE)
    tiled = render_tiles(cluster, scene, settings, grid_tiles(512, 512, 4, 4))
    serial = core.render(scene, settings)
    assert serial.stats["refined_pixels"] > 1000          # adaptive AA really ran
    assert_same_render(tiled.image, tiled.passes, serial.image, serial.passes)


def test_a_worker_killed_mid_job_changes_nothing(cluster):
    scene, settings = three_spheres(192, 192), core.RenderSettings(**ADAPTIVE)
    windows = grid_tiles(192, 192, 4, 4)
    client = cluster.client
    pids = client.run(os.getpid)
    killed = {}

    def kill_a_busy_worker(done, total):
        if killed:
            return
        busy = {addr: keys for addr, keys in client.processing().items() if keys}
        address, keys = next(iter(busy.items()))
        killed.update(pid=pids[address], tiles={int(k.split("-")[-2]) for k in keys})
        os.kill(pids[address], signal.SIGKILL)

    tiled = render_tiles(cluster, scene, settings, windows, progress=kill_a_busy_worker)
    serial = core.render(scene, settings)
    assert_same_render(tiled.image, tiled.passes, serial.image, serial.passes)
    by_window = {t.window: t for t in tiled.tiles}
    assert killed["tiles"]
    for i in killed["tiles"]:         # what the dead worker held was rendered elsewhere
        assert by_window[windows[i]].worker.split(":")[-1] != str(killed["pid"])
    client.wait_for_workers(2, timeout=60)      # the nanny restarted it for the next test
