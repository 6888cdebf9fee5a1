"""Command line: python -m core render scene.json -o out.png [options] (core/cli/).

Ctrl-C: one line, "cancelled", and exit status 130 (core/cli/main.py says how). Until
main() takes over, nothing is written, so an interrupt ends the process at once."""
import atexit
import os
import signal
import sys


def _cancelled(signum, frame):
    os.write(2, b"cancelled\n")
    os._exit(130)


if __name__ == "__main__":
    signal.signal(signal.SIGINT, _cancelled)

from .cli.main import main  # noqa: E402  (after the handler: this import is covered)
from .integrator import collection  # noqa: E402

if __name__ == "__main__":
    collection.FREEZE_AFTER = True      # the process is ours (core/integrator/collection.py)
    code = main()
    # The command is over and its outputs are whole: an interrupt while Python shuts down
    # changes nothing, so it is ignored rather than reported as a cancel.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    # Then out without tearing the interpreter down: freeing the loaded kernels' LLVM
    # modules one by one took 0.3-0.45 s of a 64x36 render's 1.2 s. Exit handlers still
    # run (Dask's among them); only module teardown is skipped.
    atexit._run_exitfuncs()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code if isinstance(code, int) else 0 if code is None else 1)
