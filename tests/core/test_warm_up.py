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
