"""Command line: python -m core render scene.json -o out.png [options]."""
from __future__ import annotations

import argparse
import sys

from .distributed_cli import add_distributed_command, run_distributed
from .render_cli import ProgressBar, add_render_command, run_render, settings_from_args

__all__ = ["ProgressBar", "main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m core", description="Whitted ray tracer")
    sub = p.add_subparsers(dest="command", required=True)
    add_render_command(sub)
    add_distributed_command(sub)
    return p


# The render command's progress bar and settings, shared with the distributed command.
_settings = settings_from_args


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "distributed":
        return run_distributed(args)
    return run_render(args)


if __name__ == "__main__":
    sys.exit(main())
