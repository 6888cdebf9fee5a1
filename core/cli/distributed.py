"""`python -m core distributed`: frames or tiles of one frame on a Dask cluster.

    python -m core distributed scene.json --local-workers 2 --tiles 4x4 -o out.png
    python -m core distributed --frames 'bundles/frame_*.whitted' \\
        --scheduler tcp://host:8786 -o 'out/frame_####.png'
"""
from __future__ import annotations

import glob
import re
import sys
import time
from pathlib import Path

import numpy as np

from ..errors import SceneError, SettingsError
from ..integrator.presets import PRESET_NAMES
from ..io.bundle import load_bundle_with_settings
from ..io.scenefile import load_scene_with_settings
from ..scene.image import write_image

QUALITY_FLAGS = (("--samples", int, "camera samples per pixel"),
                 ("--max-depth", int, "reflection/refraction bounces"),
                 ("--area-samples", int, "shadow rays per area light sample"),
                 ("--adaptive", float, "adaptive anti-aliasing threshold"),
                 ("--max-samples", int, "samples per refined pixel (--adaptive)"),
                 ("--width", int, "image width in pixels"),
                 ("--height", int, "image height in pixels"))


def add_distributed_command(subparsers) -> None:
    d = subparsers.add_parser("distributed", help="render frames or tiles on a Dask cluster",
                              description="Render bundles (one task per frame) or one frame "
                                          "in tiles on Dask workers; docs/distributed.md")
    d.add_argument("scene", nargs="?", help="scene file (.json) or bundle folder, for tiles")
    what = d.add_mutually_exclusive_group(required=True)
    what.add_argument("--frames", metavar="GLOB", help="bundle folders, one task per frame")
    what.add_argument("--tiles", metavar="COLSxROWS", help="one frame in this many tiles")
    what.add_argument("--tile-size", type=int, metavar="PIXELS", help="one frame in tiles this big")
    where = d.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing cluster: tcp://host:8786")
    where.add_argument("--local-workers", type=int, metavar="N",
                       help="start N worker processes on 127.0.0.1 and stop them afterwards")
    where.add_argument("--in-process", action="store_true",
                       help="no cluster: render every task here (a farm's one task per frame)")
    d.add_argument("--frame", type=int, metavar="N",
                   help="with --frames: the #### in its pattern is this frame number")
    d.add_argument("-o", "--output", required=True,
                   help="image (.png or .npy); frames: with #### for the frame number")
    d.add_argument("--linear", help="also write the linear image here (.npy; #### for frames)")
    d.add_argument("--passes", help="also write every pass here (.npz; #### for frames)")
    d.add_argument("--balance", action="store_true",
                   help="tiles of equal predicted cost (a Draft pass measures rays per pixel)")
    d.add_argument("--threads", type=int, default=1, help="render threads per task (0: all cores)")
    d.add_argument("--timeout", type=float, default=30.0,
                   help="seconds to wait for the scheduler and the first worker")
    d.add_argument("--preset", choices=PRESET_NAMES, help="quality preset (tiles)")
    for flag, kind, text in QUALITY_FLAGS:
        d.add_argument(flag, type=kind, help=f"{text} (tiles)")
    d.add_argument("--quiet", action="store_true", help="no progress bar")


def run_distributed(args) -> int:
    from ..distributed.jobs import DistributedError
    try:
        _check_arguments(args)
        with _runner(args) as runner:
            text = _frames(runner, args) if args.frames else _one_frame(runner, args)
    except (SceneError, SettingsError, ValueError, DistributedError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(text, file=sys.stderr)
    return 0


def _check_arguments(args) -> None:
    if args.frames and args.scene:
        raise SettingsError("--frames renders bundles; give no scene file with it")
    if not args.frames and not args.scene:
        raise SettingsError("--tiles and --tile-size need a scene file or bundle folder")
    flags = [f for f, _, _ in QUALITY_FLAGS if getattr(args, f[2:].replace("-", "_")) is not None]
    tile_only = flags + ["--preset"] * bool(args.preset) + ["--balance"] * bool(args.balance)
    if args.frames and tile_only:
        raise SettingsError(f"--frames renders each bundle with its own settings; "
                            f"{tile_only[0]} applies to tiles only")
    if args.frame is not None and not (args.frames and "#" in args.frames):
        raise SettingsError("--frame N fills the #### of a --frames pattern; give one")
    if args.local_workers is not None and args.local_workers < 1:
        raise SettingsError(f"--local-workers must be at least 1, got {args.local_workers}")
    if args.threads < 0:
        raise SettingsError(f"--threads must be 0 (all cores) or more, got {args.threads}")


def _runner(args):
    import contextlib

    from ..distributed.jobs import InProcess, dask_runner
    if args.in_process:
        return contextlib.nullcontext(InProcess())
    return dask_runner(args.scheduler, args.local_workers, timeout=args.timeout)


def _progress(args):
    from .render import ProgressBar  # the render command's bar, for the same look
    return None if args.quiet else ProgressBar()


# -- tiles -----------------------------------------------------------------------------------
def _one_frame(runner, args) -> str:
    from ..distributed.jobs import render_tiles
    from .render import settings_from_args  # the render command's settings, for the same image
    scene, defaults = _load(args.scene)
    if args.width is not None or args.height is not None:
        cam = scene.camera
        scene.camera = cam.with_resolution(args.width or cam.width, args.height or cam.height)
    settings = settings_from_args(defaults, args)
    windows, draft_seconds = _layout(scene, settings, args)
    tiled = render_tiles(runner, scene, settings, windows, progress=_progress(args))
    _write_outputs(args, tiled.image, tiled.passes)
    cam = scene.camera
    rays = ", ".join(f"{k} {v:,}" for k, v in tiled.rays.items())
    draft = f" (draft pass {draft_seconds:.2f} s)" if args.balance else ""
    return (f"{args.output}: {cam.width}x{cam.height}, {len(windows)} tiles on "
            f"{runner.workers} worker(s), makespan {tiled.makespan:.2f} s{draft}, rays "
            f"(halos included): {rays}")


def _load(path: str):
    return (load_bundle_with_settings(path) if Path(path).is_dir()
            else load_scene_with_settings(path))


def _layout(scene, settings, args) -> tuple[list, float]:
    from ..distributed.tiles import (
        balanced_tiles,
        draft_cost,
        grid_for_size,
        grid_tiles,
        parse_grid,
    )
    cam = scene.camera
    cols, rows = (parse_grid(args.tiles) if args.tiles
                  else grid_for_size(cam.width, cam.height, args.tile_size))
    if not args.balance:
        return grid_tiles(cam.width, cam.height, cols, rows), 0.0
    start = time.perf_counter()
    cost = draft_cost(scene, settings)
    return balanced_tiles(cost, cols, rows), time.perf_counter() - start


def _write_outputs(args, image, passes, frame=None) -> None:
    write_image(image, _numbered(args.output, frame))
    if args.linear:
        write_image(image, _numbered(args.linear, frame))
    if args.passes and passes is not None:
        path = Path(_numbered(args.passes, frame))
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez(path, **passes)


def _numbered(pattern: str, frame) -> str:
    """Blender's convention: a run of # becomes the frame number, zero-padded to its length."""
    if frame is None:
        return pattern
    return re.sub(r"#+", lambda m: f"{frame:0{len(m.group())}d}", pattern)


# -- frames ----------------------------------------------------------------------------------
def _frames(runner, args) -> str:
    from ..distributed.jobs import render_frames
    pattern = _numbered(args.frames, args.frame)
    bundles = sorted(glob.glob(pattern)) or ([pattern] if Path(pattern).is_dir() else [])
    if not bundles:
        raise SettingsError(f"--frames {pattern!r}: no bundle folder matches")
    if len(bundles) > 1 and "#" not in args.output:
        raise SettingsError(f"-o {args.output!r}: {len(bundles)} frames need a #### in the "
                            f"name for the frame number")
    seconds = []

    def write(i, frame):
        number = frame.frame if frame.frame is not None else i + 1
        _write_outputs(args, frame.image, frame.passes, number)
        seconds.append(frame.stats["seconds"]["total"])

    wall = render_frames(runner, bundles, {"threads": args.threads},
                         passes=bool(args.passes), on_frame=write, progress=_progress(args))
    return (f"{len(bundles)} frame(s) on {runner.workers} worker(s) in {wall:.2f} s "
            f"({sum(seconds):.2f} s of rendering)")
