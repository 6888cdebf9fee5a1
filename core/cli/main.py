"""The command line's parser and dispatch: python -m core render | distributed | calibrate.

Ctrl-C ends either command with one line on stderr, "cancelled", and exit status 130
(128 + SIGINT), wherever it lands, and leaves no output behind that the command made.

It is not Python's default KeyboardInterrupt: that exception lands in whatever the main
thread runs, and in Numba's import or cache load it was once turned into a SystemError and
three times in 48 caught and lost (the render went on and exited 0). Here nothing is ever
raised. SIGINT is blocked in the main thread, and so in every thread and process started
after it (Dask's workers too, which would otherwise each print a traceback), and one
watcher thread waits for it. When it comes:

- outside the functions that write outputs, the watcher removes the outputs this command
  created (a finished write's), says "cancelled" and ends the process at once (os._exit:
  nothing can catch it, nothing waits on a worker thread or a long call into Embree or
  LLVM);
- inside one, the write is let finish, so that no temporary file is left half made, and
  the process ends the same way the moment that function returns (a profile hook on the
  main thread sees it return), before the command goes on to report success.

A second Ctrl-C ends the process at once in any case, and main() checks for an interrupt
after the command returns or fails, whatever happened. Where threads cannot mask signals
(Windows), a plain SIGINT handler in the main thread makes the same choice.
"""
from __future__ import annotations

import _thread
import argparse
import os
import re
import signal
import sys
import threading
from pathlib import Path

from .calibrate import add_calibrate_command, run_calibrate
from .distributed import add_distributed_command, run_distributed
from .render import add_render_command, run_render

__all__ = ["main", "EXIT_CANCELLED"]

EXIT_CANCELLED = 130
# The functions that write a command's outputs, known by their names, which say so
# (core/scene/image.py write_atomically, write_image, rescue_image; core/cli/render.py
# write_all; core/cli/distributed.py _write_outputs, _write_passes and its frames' write):
# an interrupt inside one lets the outermost finish first.
WRITER_NAMES = re.compile(r"(^|_)(write|rescue)(_|$)")
# How often the watcher looks up from waiting; at the command's end it is woken at once
# (waiting out the period had cost every command 0.1 s on average, up to 0.2 s).
WATCH_SECONDS = 0.2


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m core", description="Whitted ray tracer")
    sub = p.add_subparsers(dest="command", required=True)
    add_render_command(sub)
    add_distributed_command(sub)
    add_calibrate_command(sub)
    return p


def main(argv=None) -> int:
    """Parse and run one command; 130 and "cancelled" if Ctrl-C came (module docstring)."""
    args = _parser().parse_args(argv)
    interrupt = Interrupt(args)
    with interrupt.handling():
        try:
            code = _dispatch(args)
        except BaseException:
            if not interrupt.requested:
                raise
            code = None
        if interrupt.requested:
            interrupt.finish()
            return EXIT_CANCELLED
        return code


def _dispatch(args) -> int:
    if args.command == "distributed":
        return run_distributed(args)
    if args.command == "calibrate":
        return run_calibrate(args)
    return run_render(args)


# -- outputs ---------------------------------------------------------------------------------
class Outputs:
    """The files a command writes, as they were before it started. A cancelled render (or
    one frame in tiles) removes the ones it created: each is written whole or not at all,
    but an image without the --linear twin asked for beside it is not a finished output.
    Files that were there before stay, and so do --frames' frames: each finished frame is
    kept, as a farm keeps them."""

    def __init__(self, args):
        keys = () if getattr(args, "frames", None) else ("output", "linear", "passes")
        self.names = [name for name in (getattr(args, k, None) for k in keys) if name]
        self.before = self._existing()

    def _existing(self) -> set[str]:
        return {name for name in self.names if os.path.lexists(name)}

    def remove_new(self) -> None:
        for name in sorted(self._existing() - self.before):
            try:
                if Path(name).is_file():
                    os.unlink(name)
            except OSError:
                pass


# -- Ctrl-C ----------------------------------------------------------------------------------
class Interrupt:
    """Whether Ctrl-C came during one command, and what it does then (module docstring)."""

    def __init__(self, args):
        self.requested = False
        self.outputs = Outputs(args)
        self.quiet = args.quiet           # else a progress bar draws
        # Dask's local workers are processes that multiprocessing starts (_Watching)
        self.local_workers = bool(getattr(args, "local_workers", None))
        self.finish_write_pending = False
        self._said = False

    def handling(self):
        return _Watching(self) if hasattr(signal, "pthread_sigmask") else _Handling(self)

    def arrived(self, frame) -> None:
        """Ctrl-C came while the main thread ran `frame`: end the process now, unless this
        is the first one and a write is under way, which the main thread must finish
        (finish_write_pending, for on_signal)."""
        first = not self.requested
        self.requested = True
        if first and _outermost_writer(frame) is not None:
            self.finish_write_pending = True
            return
        self.exit_now()

    def on_signal(self, signum, frame) -> None:
        """The handler in the main thread: the signal itself where nothing watches for it,
        or the watcher's interrupt_main, run where the main thread stands now."""
        if not self.finish_write_pending:
            self.arrived(frame)
        self.finish_write_pending = False
        writer = _outermost_writer(frame)
        if writer is None:                  # the write has finished meanwhile
            self.exit_now()
        sys.setprofile(self._exit_on_return(writer))

    def _exit_on_return(self, writer):
        def watch(frame, event, arg):
            if frame is writer and event == "return":      # returned, or raised
                sys.setprofile(None)
                self.exit_now()
        return watch

    def exit_now(self) -> None:
        """No write is under way (or it has just ended): remove the outputs the command
        made, say so, and end the process (no exception, which something could catch and
        go on)."""
        self.finish()
        _release_semaphores()
        os._exit(EXIT_CANCELLED)

    def finish(self) -> None:
        """What a cancelled command leaves: no output it made, and one line saying so."""
        self.outputs.remove_new()
        if not self._said:
            self._said = True
            _say(self._line())

    def _line(self) -> bytes:
        """"cancelled" on a line of its own: a progress bar may be part drawn (it ends its
        line only when done), so a terminal's line is cleared, and a log's is ended."""
        if self.quiet:
            return b"cancelled\n"
        if os.isatty(2):
            return b"\r\x1b[Kcancelled\n"
        return b"\ncancelled\n"


def _say(text: bytes) -> None:
    # Raw writes: this may run while the main thread is inside sys.stderr's own write, and
    # Python's buffered stream refuses to be entered again.
    try:
        sys.stderr.flush()
    except (RuntimeError, OSError, ValueError):
        pass
    try:
        os.write(2, text)
    except OSError:
        pass


def _release_semaphores() -> None:
    """Unlink the semaphores of multiprocessing's queues (Dask's local workers have some):
    its resource tracker outlives us and warns of every one a process leaves behind. This
    is multiprocessing's own exit clean-up, which os._exit skips."""
    util = sys.modules.get("multiprocessing.util")
    if util is not None:
        try:
            util._run_finalizers(0)
        except Exception:      # an ending process: the tracker unlinks them anyway
            pass


def _outermost_writer(frame):
    """The outermost frame of a function that writes outputs in the main thread's stack
    from `frame` out, or None: all the outputs it writes are finished when it returns."""
    found = None
    while frame is not None:
        if WRITER_NAMES.search(frame.f_code.co_name):
            found = frame
        frame = frame.f_back
    return found


class _Handling:
    """A plain SIGINT handler for the length of one command (where threads cannot mask
    signals); the one before it afterwards. Outside the main thread, commands run as they
    always did."""

    def __init__(self, interrupt: Interrupt):
        self.interrupt, self.before = interrupt, None

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            self.before = signal.signal(signal.SIGINT, self.interrupt.on_signal)
        return self.interrupt

    def __exit__(self, *exc) -> None:
        if self.before is not None:
            signal.signal(signal.SIGINT, self.before)


def _start_resource_tracker() -> None:
    """Start multiprocessing's resource tracker now, for Dask's local workers. Started
    later, it unblocks SIGINT in the thread that starts it (CPython's resource_tracker.py
    unblocks rather than restoring the mask), and that thread spawns the workers, which
    then each print a traceback on Ctrl-C."""
    from multiprocessing import resource_tracker
    resource_tracker.ensure_running()


class _Watching(_Handling):
    """SIGINT blocked in the main thread (and so in all it starts) and waited for by a
    watcher thread; the handler stays for the watcher's interrupt_main."""

    def __enter__(self):
        super().__enter__()
        if self.before is None:
            return self.interrupt
        if self.interrupt.local_workers:
            _start_resource_tracker()
        self.mask = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        self.stop = threading.Event()
        # Held while the watcher decides to end, and while it is told to: a thread told
        # to end (pthread_kill) is then always still alive.
        self.ending, self.ended = threading.Lock(), False
        self.watcher = threading.Thread(target=self._watch, name="whitted-ctrl-c", daemon=True)
        self.watcher.start()
        return self.interrupt

    def _watch(self) -> None:
        main_id = threading.main_thread().ident
        while True:
            arrived = signal.sigtimedwait({signal.SIGINT}, WATCH_SECONDS)
            with self.ending:
                if self.stop.is_set():      # the wake-up from __exit__, or the period's end
                    self.ended = True
                    return
            if arrived is None:
                continue
            self.interrupt.arrived(sys._current_frames().get(main_id))
            if self.interrupt.finish_write_pending:
                # Have the main thread run on_signal: it looks where it stands now.
                _thread.interrupt_main(signal.SIGINT)

    def __exit__(self, *exc) -> None:
        if self.before is not None:
            with self.ending:
                self.stop.set()
                if not self.ended:      # wake it now rather than at its period's end
                    signal.pthread_kill(self.watcher.ident, signal.SIGINT)
            self.watcher.join()
            signal.pthread_sigmask(signal.SIG_SETMASK, self.mask)
        super().__exit__(*exc)
