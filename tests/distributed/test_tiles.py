"""Tile layouts, and why a tile needs a halo: adaptive AA compares 4-neighbours."""
import numpy as np
import pytest

import core
from core.distributed.jobs import InProcess, render_tiles
from core.distributed.tiles import HALO, balanced_tiles, grid_for_size, grid_tiles, parse_grid
from helpers import ADAPTIVE, assert_same_render, three_spheres


def coverage(windows, width, height) -> np.ndarray:
    count = np.zeros((height, width), int)
    for x0, y0, x1, y1 in windows:
        count[y0:y1, x0:x1] += 1
    return count


def test_grid_and_balanced_tiles_cover_every_pixel_once():
    assert (coverage(grid_tiles(37, 23, 4, 3), 37, 23) == 1).all()
    cost = np.random.default_rng(1).random((23, 37)) ** 4
    assert (coverage(balanced_tiles(cost, 4, 3), 37, 23) == 1).all()
    assert grid_for_size(1920, 1080, 256) == (8, 5)
    assert parse_grid("4x2") == (4, 2)
    with pytest.raises(core.SettingsError, match="COLSxROWS"):
        parse_grid("four")
    with pytest.raises(core.SettingsError, match="do not fit"):
        grid_tiles(3, 3, 4, 1)


def test_balanced_tiles_share_the_cost_evenly():
    cost = np.ones((100, 200))
    cost[:, :20] = 50.0          # an expensive strip on the left
    tiles = balanced_tiles(cost, 2, 2)
    shares = [cost[y0:y1, x0:x1].sum() for x0, y0, x1, y1 in tiles]
    assert max(shares) / min(shares) < 1.1
    equal = [cost[y0:y1, x0:x1].sum() for x0, y0, x1, y1 in grid_tiles(200, 100, 2, 2)]
    assert max(equal) / min(equal) > 5


def test_tiles_match_the_full_frame_only_with_the_halo():
    scene, settings = three_spheres(96, 54), core.RenderSettings(**ADAPTIVE)
    full = core.render(scene, settings)
    windows = grid_tiles(96, 54, 4, 4)
    tiled = render_tiles(InProcess(), scene, settings, windows, halo=HALO)
    assert_same_render(tiled.image, tiled.passes, full.image, full.passes)
    # one sample: the error pass of the unrefined pixels is the error probes', per pixel
    assert full.stats["error_probes"]["samples"] > 0 and full.passes["error"].any()
    no_halo = render_tiles(InProcess(), scene, settings, windows, halo=0)
    assert not np.array_equal(no_halo.passes["samples"], full.passes["samples"])
