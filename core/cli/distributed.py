"""`python -m core distributed`: frames or tiles of one frame on a Dask cluster.

    python -m core distributed scene.json --local-workers 2 --tiles 4x4 -o out.png
    python -m core distributed --frames 'bundles/frame_*.whitted' \\
        --scheduler tcp://host:8786 -o 'out/frame_####.png'
"""
from __future__ import annotations

import glob
import math
import os
import re
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from ..errors import SceneError, SettingsError
from ..integrator.presets import PRESET_NAMES
from ..integrator.time_limit import check_time
from ..io.bundle import MANIFEST, load_bundle_with_settings, read_manifest
from ..io.pathcheck import Output, check_outputs, is_folder, os_phrase, scene_inputs, shown
from ..io.scenefile import load_scene_with_settings
from ..scene.image import write_atomically
# The render command's checks, settings and writing, so that both commands behave alike.
from .render import (
    ProgressBar,
    Stage,
    apply_resolution,
    check_scene_file,
    decimal_number,
    image_outputs,
    memory_size,
    positive_real,
    settings_from_args,
    warnings_as_lines,
    whole_number,
    write_all,
)

QUALITY_FLAGS = (("--samples", whole_number, "camera samples per pixel"),
                 ("--max-depth", whole_number, "reflection/refraction bounces"),
                 ("--area-samples", whole_number, "shadow rays per area light sample"),
                 ("--adaptive", decimal_number, "adaptive anti-aliasing threshold"),
                 ("--max-samples", whole_number, "samples per refined pixel (--adaptive)"),
                 ("--width", whole_number, "image width in pixels"),
                 ("--height", whole_number, "image height in pixels"))


def add_distributed_command(subparsers) -> None:
    d = subparsers.add_parser("distributed", help="render frames or tiles on a Dask cluster",
                              description="Render bundles (one task per frame) or one frame "
                                          "in tiles on Dask workers; docs/distributed.md")
    d.add_argument("scene", nargs="?", help="scene file (.json) or bundle folder, for tiles")
    what = d.add_mutually_exclusive_group(required=True)
    what.add_argument("--frames", metavar="GLOB", help="bundle folders, one task per frame")
    what.add_argument("--tiles", metavar="COLSxROWS", help="one frame in this many tiles")
    what.add_argument("--tile-size", type=whole_number, metavar="PIXELS",
                      help="one frame in tiles this big")
    where = d.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", metavar="ADDRESS", help="an existing cluster: tcp://host:8786")
    where.add_argument("--local-workers", type=whole_number, metavar="N",
                       help="start N worker processes on 127.0.0.1 and stop them afterwards")
    where.add_argument("--in-process", action="store_true",
                       help="no cluster: render every task here (a farm's one task per frame)")
    d.add_argument("--frame", type=whole_number, metavar="N",
                   help="with --frames: the #### in its pattern is this frame number")
    d.add_argument("-o", "--output", required=True,
                   help="image (.png or .npy); frames: with #### for the frame number")
    d.add_argument("--linear", help="also write the linear image here (.npy; #### for frames)")
    d.add_argument("--passes", help="also write every pass here (.npz; #### for frames)")
    d.add_argument("--balance", action="store_true",
                   help="tiles of equal predicted cost (a Draft pass measures rays per pixel)")
    d.add_argument("--threads", type=whole_number, default=1,
                   help="render threads per task (0: all cores)")
    d.add_argument("--timeout", type=decimal_number, default=30.0,
                   help="seconds to wait for the scheduler and the first worker")
    d.add_argument("--preset", choices=PRESET_NAMES, help="quality preset (tiles)")
    d.add_argument("--memory-limit", type=memory_size, metavar="SIZE",
                   help="peak memory each task may use, e.g. 8G (default: 75%% of RAM)")
    d.add_argument("--time-limit", type=positive_real("--time-limit"), metavar="SECONDS",
                   help="seconds each task may take by its ray estimate, checked before "
                   "tracing (default: refuse only what would take over 8 hours on one thread)")
    d.add_argument("--allow-outside-paths", action="store_true",
                   help="let a scene file (tiles) read textures outside its own folder")
    for flag, kind, text in QUALITY_FLAGS:
        d.add_argument(flag, type=kind, help=f"{text} (tiles)")
    d.add_argument("--quiet", action="store_true", help="no progress bar")


def run_distributed(args) -> int:
    from ..distributed.jobs import DistributedError
    with warnings_as_lines():
        try:
            _check_arguments(args)
            # Every input and output is checked before a cluster starts or a task goes out.
            job = _prepare_frames(args) if args.frames else _prepare_tiles(args)
            with _runner(args) as runner:
                text, written = job(runner)
        except (SceneError, SettingsError, ValueError, DistributedError) as exc:
            print(f"error: {exc}", file=sys.stderr)
            return 2
        except MemoryError:
            print(Stage.message(), file=sys.stderr)
            return 2
    print(text, file=sys.stderr)
    return 0 if written else 2


def _check_arguments(args) -> None:
    if args.frames and args.scene:
        raise SettingsError("--frames renders bundles; give no scene file with it")
    if not args.frames and not args.scene:
        raise SettingsError("--tiles and --tile-size need a scene file or bundle folder")
    flags = [f for f, _, _ in QUALITY_FLAGS if getattr(args, f[2:].replace("-", "_")) is not None]
    tile_only = (flags + ["--preset"] * bool(args.preset) + ["--balance"] * bool(args.balance)
                 + ["--allow-outside-paths"] * args.allow_outside_paths)
    if args.frames and tile_only:
        raise SettingsError(f"--frames renders each bundle with its own settings; "
                            f"{tile_only[0]} applies to tiles only")
    if args.frame is not None and not (args.frames and "#" in args.frames):
        raise SettingsError("--frame N fills the #### of a --frames pattern; give one")
    if args.local_workers is not None and args.local_workers < 1:
        raise SettingsError(f"--local-workers must be at least 1, got {args.local_workers}")
    if args.scheduler is not None and not args.scheduler.strip():
        raise SettingsError("--scheduler needs an address such as tcp://host:8786")
    if args.threads < 0:
        raise SettingsError(f"--threads must be 0 (all cores) or more, got {args.threads}")
    if not math.isfinite(args.timeout) or args.timeout <= 0:
        raise SettingsError(f"--timeout must be a finite number of seconds above 0, got "
                            f"{args.timeout}")


def _runner(args):
    import contextlib

    from ..distributed.jobs import InProcess, dask_runner
    if args.in_process:
        return contextlib.nullcontext(InProcess())
    return dask_runner(args.scheduler, args.local_workers, timeout=args.timeout)


def _progress(args):
    return None if args.quiet else ProgressBar()


# -- outputs ---------------------------------------------------------------------------------
def _outputs(args, frame=None, label: str = "") -> list[Output]:
    """-o, --linear and --passes, #### filled with `frame`; `label` tells frames apart in
    messages when there are several."""
    outputs = image_outputs(args)
    if args.passes:
        outputs.append(Output("--passes", args.passes, (".npz",), "pass file"))
    return [Output(o.flag + label, _numbered(o.text, frame), o.suffixes, o.what)
            for o in outputs]


def _write_outputs(outputs: list[Output], image, passes) -> bool:
    """Every output of one frame; one that fails is saved elsewhere and said so."""
    ok = write_all(image, [o.path for o in outputs if o.flag.split()[0] != "--passes"])
    for out in outputs:
        if out.flag.split()[0] == "--passes" and passes is not None:
            ok = _write_passes(out.path, passes) and ok
    return ok


def _write_passes(path: Path, passes: dict) -> bool:
    try:
        write_atomically(path, lambda stream: np.savez(stream, **passes))
        return True
    except OSError as exc:
        try:
            fd, rescued = tempfile.mkstemp(prefix=f"whitted-{path.stem[:100]}-", suffix=".npz")
            with os.fdopen(fd, "wb") as stream:
                np.savez(stream, **passes)
            instead = f"the passes were saved to {rescued} instead"
        except OSError as again:
            instead = f"nor could they be saved in the temporary folder ({again.strerror})"
        print(f"error: {shown(path)}: cannot be written ({os_phrase(exc)}); {instead}",
              file=sys.stderr)
        return False


def _numbered(pattern: str, frame) -> str:
    """Blender's convention: a run of # becomes the frame number, zero-padded to its length."""
    if frame is None:
        return pattern
    return re.sub(r"#+", lambda m: f"{frame:0{len(m.group())}d}", pattern)


# -- tiles -----------------------------------------------------------------------------------
def _prepare_tiles(args):
    """Load and check everything for one frame in tiles; the job to run on a runner."""
    outputs = _outputs(args)
    scene, defaults, inputs = _load_tile_source(args, outputs)
    check_outputs(outputs, inputs)
    apply_resolution(scene, args)
    settings = settings_from_args(defaults, args)   # the render command's, for the same image
    # The frame's estimated rays before a cluster starts: within the limit of every tile
    # together (each tile's render checks its own against the limit again).
    check_time(scene, settings, scene.camera.width * scene.camera.height,
               tasks=_tile_count(scene, args))
    return lambda runner: _one_frame(runner, args, scene, settings, outputs)


def _tile_count(scene, args) -> int:
    from ..distributed.tiles import grid_for_size, parse_grid
    cam = scene.camera
    cols, rows = (parse_grid(args.tiles) if args.tiles
                  else grid_for_size(cam.width, cam.height, args.tile_size))
    return cols * rows


def _load_tile_source(args, outputs: list[Output]):
    """(scene, its render defaults, every file it was read from) for a scene file or a
    bundle folder."""
    if is_folder(args.scene):
        if args.allow_outside_paths:
            raise SettingsError("--allow-outside-paths applies to scene files; a bundle reads "
                                "only its own files")
        scene, defaults = load_bundle_with_settings(args.scene)
        return scene, defaults, _bundle_inputs(args.scene)
    path = check_scene_file(args.scene)
    check_outputs(outputs, [("the scene file", path)])             # before the long load
    scene, defaults = load_scene_with_settings(path, allow_outside=args.allow_outside_paths)
    return scene, defaults, scene_inputs(scene, path)


def _bundle_inputs(folder, manifest: dict | None = None) -> list[tuple[str, Path]]:
    manifest = manifest or read_manifest(folder, verify=False)
    return [(f"a file of the bundle {shown(folder)}", Path(folder) / name)
            for name in (MANIFEST, *manifest["files"])]


def _one_frame(runner, args, scene, settings, outputs) -> tuple[str, bool]:
    from ..distributed.jobs import render_tiles
    windows, draft_seconds = _layout(scene, settings, args)
    tiled = render_tiles(runner, scene, settings, windows, progress=_progress(args))
    written = _write_outputs(outputs, tiled.image, tiled.passes)
    cam = scene.camera
    rays = ", ".join(f"{k} {v:,}" for k, v in tiled.rays.items())
    draft = f" (draft pass {draft_seconds:.2f} s)" if args.balance else ""
    return (f"{shown(args.output)}: {cam.width}x{cam.height}, {len(windows)} tiles on "
            f"{runner.workers} worker(s), makespan {tiled.makespan:.2f} s{draft}, rays "
            f"(halos included): {rays}"), written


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


# -- frames ----------------------------------------------------------------------------------
def _prepare_frames(args):
    """Find the bundles, read their manifests, and check every frame's outputs against
    every bundle's files and each other; the job to run on a runner."""
    pattern = _numbered(args.frames, args.frame)
    bundles = sorted(glob.glob(pattern)) or ([pattern] if is_folder(pattern) else [])
    if not bundles:
        raise SettingsError(f"--frames {shown(pattern)!r}: no bundle folder matches")
    if len(bundles) > 1 and "#" not in args.output:
        raise SettingsError(f"-o {shown(args.output)!r}: {len(bundles)} frames need a #### in "
                            f"the name for the frame number")
    manifests = [read_manifest(b, verify=False) for b in bundles]
    outputs = []
    for i, (folder, manifest) in enumerate(zip(bundles, manifests)):
        number = manifest["frame"] if manifest.get("frame") is not None else i + 1
        label = f" (bundle {shown(Path(folder).name)})" if len(bundles) > 1 else ""
        outputs.append(_outputs(args, number, label))
    inputs = [i for b, m in zip(bundles, manifests) for i in _bundle_inputs(b, m)]
    check_outputs([o for frame in outputs for o in frame], inputs)
    return lambda runner: _frames(runner, args, bundles, outputs)


def _frames(runner, args, bundles: list, outputs: list) -> tuple[str, bool]:
    from ..distributed.jobs import render_frames
    seconds, failed = [], []

    def write(i, frame):
        if not _write_outputs(outputs[i], frame.image, frame.passes):
            failed.append(i)
        seconds.append(frame.stats["seconds"]["total"])

    overrides = {"threads": args.threads}
    if args.memory_limit is not None:
        overrides["memory_limit"] = args.memory_limit
    if args.time_limit is not None:
        overrides["time_limit"] = args.time_limit
    wall = render_frames(runner, bundles, overrides, passes=bool(args.passes),
                         on_frame=write, progress=_progress(args))
    return (f"{len(bundles)} frame(s) on {runner.workers} worker(s) in {wall:.2f} s "
            f"({sum(seconds):.2f} s of rendering)"), not failed
