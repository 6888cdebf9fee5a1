"""The warm-up renders run once per kernel sources: a later process whose Numba cache was
warmed for the same sources skips them (each kernel then loads from the cache on first
use), and changed sources, or no stamp, warm up again."""
import os

import pytest

from core.integrator import warmup


@pytest.fixture
def stamp(tmp_path, monkeypatch):
    path = tmp_path / "whitted-warm-up.stamp"
    monkeypatch.setattr(warmup, "_stamp_path", lambda: str(path))
    return path


def counting_render():
    calls = []
    return calls, lambda scene, settings: calls.append(settings.samples)


def test_a_cache_warmed_for_these_sources_is_not_warmed_again(stamp):
    calls, render = counting_render()
    warmup.warm_up(render)
    assert calls == [1, 2] and stamp.exists()
    warmup.warm_up(render)
    assert calls == [1, 2]


def test_changed_kernel_sources_or_a_damaged_stamp_warm_up_again(stamp, monkeypatch):
    calls, render = counting_render()
    warmup.warm_up(render)
    monkeypatch.setattr(warmup, "_kernel_sources_digest", lambda kernels: "other sources")
    warmup.warm_up(render)
    assert calls == [1, 2, 1, 2]
    stamp.write_bytes(b"\xff\xfe not a digest")
    warmup.warm_up(render)
    assert calls == [1, 2, 1, 2, 1, 2]


def test_the_digest_follows_the_kernel_sources(tmp_path):
    (tmp_path / "a.py").write_text("x = 1\n")
    fake = type("Package", (), {"__file__": str(tmp_path / "__init__.py")})
    first = warmup._kernel_sources_digest(fake)
    (tmp_path / "a.py").write_text("x = 2\n")
    second = warmup._kernel_sources_digest(fake)
    assert second != first
    os.utime(tmp_path / "a.py", ns=(1, 1))         # Numba recompiles a touched file too
    assert warmup._kernel_sources_digest(fake) != second


def test_an_interactive_session_loads_every_kernel_even_from_a_warm_cache(stamp):
    calls, render = counting_render()
    warmup.warm_up(render)
    warmup.warm_up(render, complete=True)
    assert calls == [1, 2, 1, 2]


def test_a_cache_warmed_for_other_sources_forgets_its_kernels(stamp, monkeypatch):
    """Numba reloads a kernel whose own file is unchanged even where a helper it inlines,
    or the decorator, changed in another file: the warm-up drops such a cache's kernels."""
    calls, render = counting_render()
    warmup.warm_up(render)
    cached = stamp.parent / "light.direct_light-220.py311.1.nbc"
    index = stamp.parent / "light.direct_light-220.py311.nbi"
    cached.write_bytes(b"compiled before")
    index.write_bytes(b"index")
    warmup.warm_up(render)
    assert cached.exists() and index.exists(), "same sources: the cache is kept"
    monkeypatch.setattr(warmup, "_kernel_sources_digest", lambda kernels: "other sources")
    warmup.warm_up(render)
    assert not cached.exists() and not index.exists()
    assert calls == [1, 2, 1, 2]


COLLECTOR_DURING_RENDERS = """
import gc, sys
sys.path.insert(0, {root!r})
sys.path.insert(0, {tests!r})
import core
from core.integrator import collection, render
from core_helpers import three_spheres
collection.FREEZE_AFTER = {freeze}
seen = []              # whether the collector ran as each render loaded its kernels
prepare = render.prepare_backend
render.prepare_backend = lambda *a, **k: (seen.append(gc.isenabled()), prepare(*a, **k))[1]
scene, settings = three_spheres(8, 6), core.RenderSettings(samples=1)
for _ in range(2):
    core.render(scene, settings)
print(*seen, gc.isenabled(), gc.get_freeze_count() > 0)
"""


@pytest.mark.parametrize("freeze", [False, True])
def test_the_first_render_in_a_process_loads_its_kernels_without_collecting(freeze):
    """core/integrator/collection.py: the collector off while a process's first render
    loads its kernels, on again afterwards and during later renders; what start-up made
    frozen only where the process is ours (python -m core)."""
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    code = COLLECTOR_DURING_RENDERS.format(root=str(root), tests=str(root / "tests" / "core"),
                                           freeze=freeze)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, timeout=600).stdout.split()
    assert out == ["False", "True", "True", str(freeze)]


def test_kernels_compile_with_collection_on_even_inside_a_paused_render(stamp):
    """Numba's compiler makes cyclic garbage as it goes: the warm-up's renders collect it
    (less often than Python's default), and the pause around them is restored after."""
    import gc
    from core.integrator import collection
    seen = []

    def render(scene, settings):
        seen.append((gc.isenabled(), gc.get_threshold()[0]))

    before = gc.get_threshold()
    gc.disable()
    try:
        warmup.warm_up(render)
        after = gc.isenabled()
    finally:
        gc.enable()
    assert seen == [(True, collection.COMPILE_THRESHOLD)] * 2
    assert after is False and gc.get_threshold() == before
