"""Ctrl-C during `python -m core render | distributed`: one line, "cancelled", exit status
130, no traceback, and no output left that the command made (core/cli/main.py).

Each test starts the command in a session of its own and sends SIGINT to the whole
process group, as a terminal does, at a moment found by watching the process: a library
mapped (the core's import, Numba's), the progress bar drawn (the render), a temporary
output file made (the write)."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from core.cli.main import EXIT_CANCELLED, Outputs, _outermost_writer
from core_helpers import ROOT

pytestmark = pytest.mark.skipif(not Path("/proc/self/maps").exists(),
                                reason="the moments are found through /proc")


def scene_file(folder: Path, width=400, height=300, samples=4) -> Path:
    doc = {"format": "whitted-scene", "version": 1,
           "camera": {"eye": [0, -4, 2], "target": [0, 0, 0.5], "width": width,
                      "height": height},
           "materials": {"glass": {"diffuse": 0, "transmit": 1, "ior": 1.5},
                         "floor": {"diffuse": [0.6, 0.6, 0.6]}},
           "objects": [{"type": "sphere", "center": [0, 0, 1], "radius": 1,
                        "material": "glass"},
                       {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1],
                        "material": "floor"}],
           "lights": [{"type": "point", "position": [3, -3, 5], "power": 500}],
           "render": {"samples": samples, "max_depth": 4}}
    path = folder / "scene.json"
    path.write_text(json.dumps(doc))
    return path


class Command:
    """`python -m core ...` in its own session, its stderr gathered as it comes."""

    def __init__(self, *args, python=("-m", "core")):
        self.proc = subprocess.Popen([sys.executable, *python, *map(str, args)],
                                     cwd=ROOT, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.PIPE, start_new_session=True)
        self.err = bytearray()
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self):
        for chunk in iter(lambda: self.proc.stderr.read1(4096), b""):
            self.err += chunk

    def wait_until(self, moment, timeout=120.0, poll=0.001) -> bool:
        """Wait until moment() holds; False if the command ended first."""
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if moment():
                return True
            if self.proc.poll() is not None:
                return False
            time.sleep(poll)
        raise AssertionError(f"the moment never came: {self.stderr()[-2000:]}")

    def interrupt(self):
        os.killpg(self.proc.pid, signal.SIGINT)

    def finish(self, timeout=60) -> int:
        code = self.proc.wait(timeout=timeout)
        self.reader.join(timeout=10)
        return code

    def stderr(self) -> str:
        return bytes(self.err).decode(errors="replace")

    def maps(self, name: str) -> bool:
        try:
            return name in Path(f"/proc/{self.proc.pid}/maps").read_text()
        except OSError:
            return False

    def left_in_session(self) -> list[str]:
        """Processes of its session still running (Dask's workers, say)."""
        ps = subprocess.run(["ps", "-o", "pid=,args=", "-s", str(self.proc.pid)],
                            capture_output=True, text=True)
        return ps.stdout.split("\n")[:-1]


def part_file(folder: Path, prefix: str = "."):
    return lambda: any(p.name.startswith(prefix) and p.name.endswith(".part")
                       for p in folder.iterdir())


def assert_cancelled(command: Command, *outputs: Path):
    code = command.finish()
    err = command.stderr()
    assert code == EXIT_CANCELLED, err[-3000:]
    assert "Traceback" not in err and "Error" not in err, err[-3000:]
    # The one line, after the prediction the render prints first and whatever the progress
    # bar drew (\r-separated, on one line).
    lines = [line for line in err.split("\n") if line.strip()]
    assert lines[-1] == "cancelled", err[-3000:]
    assert all(line.lstrip("\r").startswith(("[", "predicted ")) for line in lines[:-1]), \
        err[-3000:]
    for out in outputs:
        assert not out.exists(), f"{out} was left behind"
        assert not part_file(out.parent)(), sorted(p.name for p in out.parent.iterdir())


@pytest.fixture(scope="module")
def warm(tmp_path_factory):
    """A render first, so that Numba's cache holds the kernels and the moments below are
    those of a usual run (loading, not compiling, the kernels)."""
    folder = tmp_path_factory.mktemp("warm")
    run = subprocess.run([sys.executable, "-m", "core", "render",
                          scene_file(folder, 16, 12, 1), "-o", folder / "w.png", "--quiet"],
                         cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-2000:]


def test_ctrl_c_while_python_imports_the_core(warm, tmp_path):
    out = tmp_path / "out.png"
    command = Command("render", scene_file(tmp_path), "-o", out, "--quiet")
    assert command.wait_until(lambda: command.maps("_multiarray_umath"))
    command.interrupt()
    assert_cancelled(command, out)


# When the render is under way: Numba's compiler mapped and half a second more; on the
# NumPy back end, which loads no compiler, NumPy mapped and the import's second or so more.
NUMPY_BACK_END = os.environ.get("WHITTED_BACKEND") == "numpy"
RENDERING, RENDERING_AFTER = ("_multiarray_umath", 2.0) if NUMPY_BACK_END else ("llvmlite", 0.5)


@pytest.mark.skipif(NUMPY_BACK_END,
                    reason="the NumPy back end loads no kernels")
@pytest.mark.parametrize("after", [0.0, 0.15, 0.3, 0.6])
def test_ctrl_c_while_the_kernels_load_is_never_lost(warm, tmp_path, after):
    """From Numba's import (llvmlite mapped) on through the loading of its cache."""
    out = tmp_path / "out.png"
    command = Command("render", scene_file(tmp_path), "-o", out, "--quiet")
    assert command.wait_until(lambda: command.maps("llvmlite"))
    time.sleep(after)
    command.interrupt()
    assert_cancelled(command, out)


@pytest.mark.parametrize("threads", [1, 2])
def test_ctrl_c_while_rendering(warm, tmp_path, threads):
    out = tmp_path / "out.png"
    command = Command("render", scene_file(tmp_path, 640, 480, 16), "-o", out,
                      "--threads", threads)
    assert command.wait_until(lambda: b"%" in command.err)      # the bar has drawn
    command.interrupt()
    assert_cancelled(command, out)


def test_ctrl_c_while_writing_leaves_neither_output(warm, tmp_path):
    """During the second output's write: it is let finish (no temporary file is left), then
    both go, as the command made them."""
    out, linear = tmp_path / "out.png", tmp_path / "lin.npy"
    command = Command("render", scene_file(tmp_path, 1600, 1200, 1), "-o", out,
                      "--linear", linear, "--quiet")
    assert command.wait_until(part_file(tmp_path, ".lin.npy"), poll=0.0002)
    command.interrupt()
    assert_cancelled(command, out, linear)


def test_ctrl_c_while_writing_the_png(warm, tmp_path):
    out = tmp_path / "out.png"
    command = Command("render", scene_file(tmp_path, 1600, 1200, 1), "-o", out, "--quiet")
    assert command.wait_until(part_file(tmp_path), poll=0.0002)
    command.interrupt()
    assert_cancelled(command, out)


def test_an_output_that_was_there_before_stays(warm, tmp_path):
    out = tmp_path / "out.png"
    out.write_bytes(b"the user's file")
    command = Command("render", scene_file(tmp_path, 640, 480, 16), "-o", out)
    assert command.wait_until(lambda: b"%" in command.err)
    command.interrupt()
    assert command.finish() == EXIT_CANCELLED
    assert out.read_bytes() == b"the user's file"


@pytest.mark.parametrize("moment", ["render", "write"])
def test_ctrl_c_in_distributed_tiles_in_process(warm, tmp_path, moment):
    out = tmp_path / "out.png"
    size = (640, 480) if moment == "render" else (1600, 1200)
    command = Command("distributed", scene_file(tmp_path, *size, 4 if moment == "render" else 1),
                      "--in-process", "--tiles", "2x2", "-o", out)
    if moment == "render":
        assert command.wait_until(lambda: b"%" in command.err)
    else:
        assert command.wait_until(part_file(tmp_path), poll=0.0002)
    command.interrupt()
    assert_cancelled(command, out)


def test_ctrl_c_in_distributed_on_local_workers(warm, tmp_path):
    """The workers ignore it (no traceback from each), and none is left running."""
    out = tmp_path / "out.png"
    command = Command("distributed", scene_file(tmp_path, 320, 240, 16), "--local-workers",
                      "2", "--tiles", "4x4", "-o", out)
    assert command.wait_until(lambda: b"%" in command.err)      # a tile came back
    command.interrupt()
    assert_cancelled(command, out)
    deadline = time.monotonic() + 30
    while command.left_in_session() and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not command.left_in_session()


@pytest.mark.parametrize("moment", ["render", "write"])
def test_without_a_watcher_thread_a_plain_handler_does_the_same(warm, tmp_path, moment):
    """Where threads cannot mask signals (Windows), the handler in the main thread."""
    out = tmp_path / "out.png"
    size = (640, 480, 16) if moment == "render" else (1600, 1200, 1)
    code = ("import signal, sys; del signal.pthread_sigmask\n"
            "from core.cli.main import main\n"
            f"sys.exit(main(['render', {str(scene_file(tmp_path, *size))!r}, '-o', "
            f"{str(out)!r}, '--quiet']))")
    command = Command(python=("-c", code))
    if moment == "render":
        assert command.wait_until(lambda: command.maps(RENDERING))
        time.sleep(RENDERING_AFTER)
    else:
        assert command.wait_until(part_file(tmp_path), poll=0.0002)
    command.interrupt()
    assert_cancelled(command, out)


# -- the parts, in this process --------------------------------------------------------------
def test_a_command_ends_without_waiting_out_the_watchers_period(monkeypatch):
    """The watcher is woken at the command's end, not waited for: with a period of a
    minute the command still ends at once, its watcher gone, SIGINT unmasked again and no
    interrupt recorded for the wake-up."""
    import types
    from core.cli import main as cli_main
    monkeypatch.setattr(cli_main, "WATCH_SECONDS", 60.0)
    interrupt = cli_main.Interrupt(types.SimpleNamespace(quiet=True, output=None))
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, set())
    watching = interrupt.handling()
    start = time.monotonic()
    with watching:
        time.sleep(0.05)            # the watcher inside its wait
    assert time.monotonic() - start < 10
    assert not watching.watcher.is_alive()
    assert not interrupt.requested
    assert signal.pthread_sigmask(signal.SIG_BLOCK, set()) == mask


def test_the_outermost_writing_function_is_the_one_waited_for():
    def _write_all():
        return write_image()

    def write_image():
        return sys._getframe().f_back, sys._getframe()

    def render():
        return sys._getframe()

    outer, inner = _write_all()
    assert _outermost_writer(inner) is outer
    assert _outermost_writer(render()) is None
    assert _outermost_writer(None) is None


def test_a_cancel_removes_only_the_outputs_the_command_made(tmp_path):
    class Args:
        output, linear, passes = str(tmp_path / "old.png"), str(tmp_path / "new.npy"), None
    (tmp_path / "old.png").write_bytes(b"old")
    outputs = Outputs(Args())
    (tmp_path / "new.npy").write_bytes(b"new")
    outputs.remove_new()
    assert (tmp_path / "old.png").read_bytes() == b"old"
    assert not (tmp_path / "new.npy").exists()


def test_frames_are_kept_when_cancelled(tmp_path):
    class Args:
        frames, output, linear, passes = "b_*", str(tmp_path / "f_####.png"), None, None
    assert Outputs(Args()).names == []
