"""The kernels' first compile runs in a process of its own as soon as the add-on is
enabled (addon/kernel_compile.py): its progress is read, the cache it fills is the one a
render then loads, and a render waiting on it can be cancelled."""
import time

from blender_helpers import bpy  # noqa: F401  (the whitted package path)


def test_headless_and_opted_out_sessions_start_nothing(whitted, monkeypatch):
    from whitted.addon import kernel_compile
    monkeypatch.delenv("WHITTED_NO_BACKGROUND_COMPILE", raising=False)
    assert kernel_compile.start("whitted", background=True) is None
    monkeypatch.setenv("WHITTED_NO_BACKGROUND_COMPILE", "1")
    assert kernel_compile.start("whitted", background=False) is None


def test_background_compile_fills_an_empty_cache_and_reports_progress(whitted, monkeypatch,
                                                                       tmp_path):
    from whitted.addon import kernel_compile
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("WHITTED_NO_BACKGROUND_COMPILE", raising=False)
    monkeypatch.setattr(kernel_compile, "STATE", dict(kernel_compile.STATE, process=None))
    process = kernel_compile.start("whitted", background=False)
    assert process is not None and kernel_compile.running()
    assert kernel_compile.start("whitted", background=False) is None    # one at a time
    # A render that starts now waits, and Esc ends the wait at once.
    began = time.perf_counter()
    assert kernel_compile.wait(cancel=lambda: True) is False
    assert time.perf_counter() - began < 1.0
    heard = []
    assert kernel_compile.wait(notify=heard.append, poll=0.5) is True
    state = kernel_compile.STATE
    assert process.returncode == 0 and state["status"] == "", state["status"]
    assert state["compiled"] is True and state["seconds"] > 0
    assert 0 < state["done"] <= state["total"]
    assert any("background compile" in line and "%" in line for line in heard)
    assert list(tmp_path.rglob("whitted-warm-up.stamp")), "the warm-up stamp is written"
    assert len(list(tmp_path.rglob("*.nbi"))) >= state["done"] / 2
    # The cache is warm now: a second start finds the stamp and exits at once.
    again = kernel_compile.start("whitted", background=False)
    assert kernel_compile.wait() is True
    assert again.returncode == 0 and state["compiled"] is False


def test_a_garbled_progress_stream_still_ends_the_wait(whitted, monkeypatch):
    """A stray print or a cut line from the process must not kill the reader before it
    sets DONE: a render waiting on it would wait for nothing."""
    import io

    from whitted.addon import kernel_compile

    class Garbled:
        stdout = io.StringIO("total 12\ncompiled x\nhello from numba\ndone compiled\n"
                             "compiled 3\n")
        returncode = 0

        def wait(self):
            return 0

    monkeypatch.setattr(kernel_compile, "STATE", dict(kernel_compile.STATE, total=0,
                                                      done=0, seconds=None, status=""))
    kernel_compile.DONE.clear()
    kernel_compile._read(Garbled())
    assert kernel_compile.DONE.is_set()
    state = kernel_compile.STATE
    assert state["total"] == 12 and state["done"] == 3
    assert "stopped" in state["status"], state["status"]    # no finished line was read
