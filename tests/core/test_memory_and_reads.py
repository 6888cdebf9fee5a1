"""Issue 23 item 6: reads bounded by the bytes read and never blocking, size and nesting
checks in bounded memory, textures decoded once and in the budget, generated triangles
counted before any is made, and running out of memory one clear line, never a hang."""
from __future__ import annotations

import io
import json
import os
import re
import resource
import subprocess
import sys
import threading
import tracemalloc
from pathlib import Path

import numpy as np
import pytest

import core
from core import files
from core.integrator import budget
from core.io import schema
from core.settings import RenderSettings

ROOT = Path(__file__).resolve().parents[2]
BASE = {"format": "whitted-scene", "version": 1,
        "camera": {"eye": [0, -5, 1.5], "target": [0, 0, 0.5], "width": 16, "height": 12},
        "materials": {"m": {"diffuse": [0.8, 0.3, 0.2]}},
        "objects": [{"type": "sphere", "center": [0, 0, 1], "radius": 1, "material": "m"}],
        "lights": [{"type": "point", "position": [2, -2, 4], "power": 500}]}


def within(seconds: float, fn):
    """fn()'s exception or result, failing the test if it does not return in time."""
    box = {}

    def run():
        try:
            box["value"] = fn()
        except BaseException as exc:        # noqa: BLE001 - handed to the test
            box["error"] = exc
    t = threading.Thread(target=run, daemon=True)
    t.start()
    t.join(seconds)
    assert not t.is_alive(), f"blocked for more than {seconds} s"
    return box


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_load_scene_of_a_fifo_is_an_error_not_a_wait(tmp_path):
    fifo = tmp_path / "scene.json"
    os.mkfifo(fifo)
    box = within(10, lambda: core.load_scene(fifo))
    assert isinstance(box.get("error"), core.SceneError)
    assert "FIFO" in str(box["error"]) and "scene.json" in str(box["error"])


def test_load_scene_of_a_device_is_an_error():
    with pytest.raises(core.SceneError, match="character device"):
        core.load_scene("/dev/zero")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_texture_from_the_api_is_an_error_not_a_wait(tmp_path):
    fifo = tmp_path / "t.png"
    os.mkfifo(fifo)
    box = within(10, lambda: core.ImageTexture.from_file(str(fifo)))
    assert isinstance(box.get("error"), core.SceneError)
    assert "FIFO" in str(box["error"])


class Endless(io.RawIOBase):
    """A stream that never ends, as /dev/zero or a FIFO fed forever: st_size says 0."""
    read_bytes = 0

    def readable(self):
        return True

    def read(self, n=-1):
        n = 1 << 16 if n is None or n < 0 else n
        self.read_bytes += n
        return b"\0" * n


def test_reads_stop_after_the_limit_whatever_st_size_says():
    stream = Endless()
    with pytest.raises(files.TooLarge):
        files.read_at_most(stream, 5_000_000)
    assert stream.read_bytes <= 5_000_001 + files.READ_BLOCK


def test_a_scene_file_over_the_limit_is_refused_by_bytes_read(tmp_path, monkeypatch):
    from core.io import scenefile
    monkeypatch.setattr(scenefile, "MAX_SCENE_FILE_BYTES", 1000)
    path = tmp_path / "s.json"
    path.write_text(json.dumps(BASE) + " " * 2000)
    with pytest.raises(core.SceneError, match="more than 1,000 bytes"):
        core.load_scene(path)


def _reference_depth(text: bytes) -> int:
    depth = deepest = 0
    inside = escaped = False
    for ch in text.decode("latin-1"):
        if inside:
            inside = not (ch == '"' and not escaped)
            escaped = ch == "\\" and not escaped
        elif ch == '"':
            inside = True
        elif ch in "[{":
            depth += 1
            deepest = max(deepest, depth)
        elif ch in "]}":
            depth -= 1
    return deepest


@pytest.mark.parametrize("block", [1, 2, 3, 5, 64])
def test_nesting_is_counted_alike_across_block_boundaries(block, monkeypatch):
    monkeypatch.setattr(schema, "NESTING_BLOCK", block)
    for text in [b'{"a": "[[[[", "b": [[1]]}', b'["\\\\", [["\\"[["]]]', b'[["\\\\\\"[", {}]]',
                 b'{"k\\\\": [[[[]]]], "x": "}}}}"}', json.dumps(BASE).encode()]:
        assert schema.nesting_depth(text) == _reference_depth(text), text


def test_the_nesting_check_of_a_50_mb_string_costs_a_few_blocks():
    text = b'{"name": "' + b"x" * 50_000_000 + b'", "a": [[1]]}'
    tracemalloc.start()
    try:
        depth = schema.nesting_depth(text)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert depth == 3
    assert peak < 64 * 2**20, f"{peak:,} bytes for a 50 MB string"     # the regex: ~6 GB


def _forty_materials(tmp_path) -> Path:
    from PIL import Image
    Image.new("RGB", (64, 32), (100, 150, 200)).save(tmp_path / "t.png")
    doc = json.loads(json.dumps(BASE))
    doc["materials"] = {f"m{i}": {"diffuse": [0.5] * 3,
                                  "texture": {"type": "image", "path": "t.png"}}
                        for i in range(40)}
    doc["materials"]["lin"] = {"texture": {"type": "image", "path": "t.png",
                                           "colorspace": "Non-Color"}}
    doc["objects"] = [{"type": "sphere", "center": [i, 0, 1], "radius": 0.4,
                       "material": f"m{i}"} for i in range(40)]
    (tmp_path / "s.json").write_text(json.dumps(doc))
    return tmp_path / "s.json"


def test_a_texture_used_by_40_materials_is_decoded_once(tmp_path, monkeypatch):
    from core.scene import image
    calls = []
    real = image.read_image
    monkeypatch.setattr(image, "read_image", lambda *a: calls.append(a) or real(*a))
    scene = core.load_scene(_forty_materials(tmp_path))
    assert len(calls) == 2                  # once per colour space
    pixels = {id(m.texture.pixels) for m in scene.materials[:40]}
    assert len(pixels) == 1


def test_textures_are_in_the_budget_each_once(tmp_path):
    scene = core.load_scene(_forty_materials(tmp_path))
    est = budget.estimate(scene, RenderSettings(samples=1), 16 * 12)
    one = 64 * 32 * 3 * 4
    assert est.textures in (2 * one, 2 * one + 0)       # two decodes (sRGB, Non-Color)
    # Too large a texture is named as the part to lower.
    scene.materials[0].texture.pixels = np.zeros((8192, 8192, 3), np.float32)
    with pytest.raises(core.SettingsError, match=r"lower the textures' resolution"):
        budget.fit(scene, RenderSettings(samples=1, memory_limit=700 * 2**20), 16 * 12)


def test_generated_triangles_are_counted_before_any_is_made(tmp_path, monkeypatch):
    from core.scene import generators
    monkeypatch.setitem(generators.GENERATORS, "terrain",
                        lambda **_: pytest.fail("a terrain was generated"))
    doc = json.loads(json.dumps(BASE))
    doc["objects"] += [{"type": "generated", "generator": "terrain",
                        "params": {"resolution": 2049}, "material": "m"}] * 6
    path = tmp_path / "s.json"
    path.write_text(json.dumps(doc))
    assert path.stat().st_size < 1500
    with pytest.raises(core.SceneError, match=r"50,331,648 triangles together, more than "
                                              r"the 33,554,432"):
        core.load_scene(path)


def test_triangle_counts_match_what_generators_make():
    from core.scene.generators import GENERATORS, triangle_count
    for gen, params in [("terrain", {"resolution": 17}), ("uv_sphere", {"segments": 9,
                                                                        "rings": 5}),
                        ("uv_sphere", {}), ("box", {})]:
        assert triangle_count(gen, params) == len(GENERATORS[gen](**params)[1])


# -- out of memory under an address-space limit (ulimit -v) ----------------------------------
def _terrain_scene(tmp_path) -> Path:
    doc = json.loads(json.dumps(BASE))
    doc["objects"] = [{"type": "generated", "generator": "terrain",
                       "params": {"resolution": 2049}, "material": "m"}]
    doc["camera"].update(eye=[0, -30, 10], target=[0, 0, 0], width=64, height=48)
    path = tmp_path / "terrain.json"
    path.write_text(json.dumps(doc))
    return path


@pytest.mark.skipif(sys.platform != "linux", reason="RLIMIT_AS as Linux keeps it")
def test_running_out_of_memory_is_one_line_never_a_traceback_or_a_hang(tmp_path):
    scene = _terrain_scene(tmp_path)
    # The CLI's own back end: under WHITTED_BACKEND=numpy the reference's embreex, out of
    # memory in its BVH build, crashes the process (SIGSEGV after "ERROR CAUGHT IN
    # EMBREE", measured at 2.2 GiB): embreex's, not ours to catch; the compiled back end
    # builds through core/embree/library.py, which turns it into a MemoryError.
    env = {**os.environ, "PYTHONPATH": str(ROOT), "WHITTED_BACKEND": "numba"}
    # The kernels compiled (or loaded) once without a limit: LLVM compiling under one is
    # not ours to make graceful (it aborted once, see docs/robustness.md).
    subprocess.run([sys.executable, "-m", "core", "render", str(ROOT / "scenes/three_spheres.json"),
                    "-o", str(tmp_path / "warm.png"), "--quiet", "--width", "8", "--height", "6"],
                   env=env, check=True, capture_output=True, timeout=600)
    seen = set()
    for gib in (0.8, 1.5, 2.2):
        limit = int(gib * 2**30)
        run = subprocess.run(
            [sys.executable, "-m", "core", "render", str(scene), "-o", str(tmp_path / "o.png"),
             "--quiet"], env=env, capture_output=True, text=True, timeout=180,
            preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_AS, (limit, limit)))
        assert "Traceback" not in run.stderr, run.stderr
        assert run.returncode in (0, 2), (gib, run.returncode, run.stderr)
        if run.returncode == 2:
            errors = [ln for ln in run.stderr.splitlines() if ln.startswith("error:")]
            assert len(errors) == 1, run.stderr
            assert re.search(r"out of memory while \w+|memory limit", errors[0]), errors[0]
            assert re.search(r"lower (the|its)", errors[0]), errors[0]
            seen.add("out of memory" if "out of memory" in errors[0] else "budget")
            assert not (tmp_path / "o.png").exists()
    assert seen, "no limit tried ran out of memory: lower them"
