"""The command line's parser and dispatch: python -m core render | distributed."""
from __future__ import annotations

import argparse

from .distributed import add_distributed_command, run_distributed
from .render import add_render_command, run_render

__all__ = ["main"]


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m core", description="Whitted ray tracer")
    sub = p.add_subparsers(dest="command", required=True)
    add_render_command(sub)
    add_distributed_command(sub)
    return p


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "distributed":
        return run_distributed(args)
    return run_render(args)

