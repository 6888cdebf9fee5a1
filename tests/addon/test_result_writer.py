"""addon/result.py's RowWriter against a stand-in engine: rows arrive as tiles, no
full-frame copy is kept, the final write-back goes in tiles and stops on Esc."""
import numpy as np
import pytest

from blender_helpers import bpy  # noqa: F401  (puts the `whitted` package on the path)


class Rect:
    def __init__(self, channels, log):
        self.channels, self.log = channels, log

    def foreach_set(self, values):
        self.log.append(np.array(values, dtype=np.float32).reshape(-1, self.channels))


class Passes(dict):
    def find_by_name(self, name, view):
        return self.get(name)


class Pass:
    def __init__(self, name, channels, log):
        self.name, self.channels, self.rect = name, channels, Rect(channels, log)


class StandInEngine:
    """begin_result / end_result as Blender's, recording each tile's rectangle and
    pixels; the canvas is the render result, row 0 at the bottom."""

    def __init__(self, width, height, passes=(("Depth", 1),)):
        self.tiles, self.width = [], width
        self.canvas = {"Combined": np.zeros((height, width, 4), np.float32),
                       **{name: np.zeros((height, width, c), np.float32) for name, c in passes}}

    def begin_result(self, x, y, w, h, layer=""):
        logs = {name: [] for name in self.canvas}
        channels = {name: a.shape[2] for name, a in self.canvas.items()}
        layer_ = type("Layer", (), {})()
        layer_.passes = Passes({name: Pass(name, channels[name], logs[name])
                                for name in self.canvas})
        result = type("Result", (), {})()
        result.layers, result.box, result.logs = [layer_], (x, y, w, h), logs
        return result

    def end_result(self, result):
        x, y, w, h = result.box
        self.tiles.append(result.box)
        for name, log in result.logs.items():
            if log:
                self.canvas[name][y:y + h, x:x + w] = log[-1].reshape(h, w, -1)


def top_down(canvas):
    return canvas[::-1]


def test_runs_of_pixels_become_whole_row_tiles_in_image_order():
    from whitted.addon.result import RowWriter
    w, h = 7, 5
    image = np.random.default_rng(1).random((h * w, 4), dtype=np.float32)
    engine = StandInEngine(w, h)
    writer = RowWriter(engine, (0, 0, w, h), opaque=False)
    for first in range(0, h * w, 3):          # runs of 3 pixels: rows end mid-run
        writer.add(first, image[first:first + 3])
    assert all(box[2] == w for box in engine.tiles)
    assert sum(box[3] for box in engine.tiles) == h
    assert np.array_equal(top_down(engine.canvas["Combined"]).reshape(-1, 4), image)
    assert len(writer._carry) == 0


def test_final_write_back_is_tiled_and_converts_depth_per_tile(monkeypatch):
    from whitted.addon import result as result_module
    monkeypatch.setattr(result_module, "TILE_PIXELS", 20)
    w, h = 10, 9
    image = np.random.default_rng(2).random((h, w, 4), dtype=np.float32)
    depth = np.full((h, w), np.float32(3e38))
    depth[0, 0] = 2.5
    engine = StandInEngine(w, h)
    writer = result_module.RowWriter(engine, (0, 0, w, h))
    assert writer.finish(image, {"depth": depth, "samples": None}, changed=True)
    assert [box[3] for box in engine.tiles] == [2, 2, 2, 2, 1]
    assert np.array_equal(top_down(engine.canvas["Combined"])[..., :3], image[..., :3])
    assert np.all(engine.canvas["Combined"][..., 3] == 1.0)        # opaque
    written = top_down(engine.canvas["Depth"])[..., 0]
    assert written[0, 0] == 2.5 and written[0, 1] == pytest.approx(1e10)


def test_esc_stops_the_final_write_back_between_tiles(monkeypatch):
    from whitted.addon import result as result_module
    monkeypatch.setattr(result_module, "TILE_PIXELS", 20)
    w, h = 10, 9
    engine = StandInEngine(w, h)
    writer = result_module.RowWriter(engine, (0, 0, w, h))
    polls = []

    def cancel():
        polls.append(1)
        return len(polls) > 2          # Esc goes down after two tiles

    done = writer.finish(np.ones((h, w, 4), np.float32), {}, changed=True, cancel=cancel)
    assert done is False and len(engine.tiles) == 2


def test_nothing_is_written_again_when_nothing_changed_and_no_pass_is_shown():
    from whitted.addon.result import RowWriter
    engine = StandInEngine(4, 4)
    assert RowWriter(engine, (0, 0, 4, 4)).finish(np.ones((4, 4, 4), np.float32),
                                                  {"samples": None}, changed=False)
    assert engine.tiles == []
