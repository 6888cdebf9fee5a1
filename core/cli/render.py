"""`python -m core render`: a scene file to an image, with every failure a one-line error.

Exit status 0: the image was written. 2: bad input, an output that cannot be written, or
non-finite radiance in the result; the message says what and where, never a traceback.
Outputs are checked before the render starts, and a finished image that cannot be written
where asked is saved elsewhere and named, not lost.
"""
from __future__ import annotations

import argparse
import contextlib
import math
import re
import sys
import time
import warnings
from dataclasses import asdict, fields
from pathlib import Path

from ..errors import SceneError, SettingsError
from ..integrator import allocator
from ..integrator.pilot import run_pilot
from ..integrator.predict import prediction
from ..integrator.presets import PRESET_NAMES, preset_settings
from ..integrator.target import render
from ..io.pathcheck import (
    Output,
    check_input_file,
    check_outputs,
    os_phrase,
    scene_inputs,
    shown,
)
from ..io.scenefile import load_scene_with_settings
from ..scene.image import rescue_image, write_image
from ..settings import RenderSettings
from ..wavefront.stats import time_split_text

UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


# What the command line takes as numbers: ASCII digits only. Python's int() and float()
# also read '٤' (Arabic-Indic four), '１６' and '1_0', which no user means as a count.
_WHOLE = re.compile(r"[-+]?[0-9]+", re.ASCII)
_DECIMAL = re.compile(r"[-+]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][-+]?[0-9]+)?"
                      r"|[-+]?(?:nan|inf|infinity)", re.ASCII | re.IGNORECASE)


def _refused_number(text: str, kind: str) -> argparse.ArgumentTypeError:
    odd = next((c for c in text if not (c.isascii() and c.isprintable())), None)
    why = (f": {odd!r} is not one of the digits 0-9" if odd is not None
           else ": '_' is not allowed in numbers here" if "_" in text else "")
    return argparse.ArgumentTypeError(f"{text!r} is not {kind}{why}; write it with the "
                                      f"digits 0-9")


def whole_number(text: str) -> int:
    """A whole number in ASCII digits ('16', '-1'); refused: '٤', '1_0', '1e3', '4.0'."""
    if not _WHOLE.fullmatch(text.strip()):
        raise _refused_number(text, "a whole number")
    return int(text)


def decimal_number(text: str) -> float:
    """A number in ASCII digits ('0.05', '1e-3'; 'nan' and 'inf' are left to the checks
    of each option, which say why they are refused); refused: '٠٫٥', '1_0'."""
    if not _DECIMAL.fullmatch(text.strip()):
        raise _refused_number(text, "a number")
    return float(text)


def memory_size(text: str) -> int:
    """'8G', '512M', '1.5GiB' or a number of bytes."""
    match = re.fullmatch(r"\s*([0-9]+(?:\.[0-9]+)?)\s*([KMGT]?)(?:i?B)?\s*", text,
                         re.IGNORECASE | re.ASCII)
    if not match:
        raise argparse.ArgumentTypeError(f"{text!r} is not a size: write e.g. 8G, 512M or "
                                         f"a number of bytes")
    size = int(float(match[1]) * UNITS[match[2].upper()])
    if size <= 0:
        raise argparse.ArgumentTypeError(f"{text!r}: the memory limit must be > 0")
    return size


def positive_real(flag: str, upper: float = math.inf):
    """An argparse type: a finite number > 0 (and < upper), in ASCII digits."""
    def parse(text: str) -> float:
        if not re.fullmatch(r"\s*[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?\s*", text):
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: write a number > 0, e.g. 0.01")
        value = float(text)
        if not (0.0 < value < upper):
            bound = f" and < {upper:g}" if upper < math.inf else ""
            raise argparse.ArgumentTypeError(f"{flag} {text!r}: must be > 0{bound}")
        return value
    return parse


def add_render_command(sub) -> None:
    r = sub.add_parser("render", help="render a scene file")
    r.add_argument("scene", help="scene file (.json, see docs/scene-format.md)")
    r.add_argument("-o", "--output", required=True,
                   help="image to write: .png (sRGB, 8 bit) or .npy (linear float32 RGBA)")
    r.add_argument("--linear", help="also write the linear image here (.npy)")
    r.add_argument("--samples", type=whole_number, help="camera samples per pixel")
    r.add_argument("--max-depth", type=whole_number, help="reflection/refraction bounces")
    r.add_argument("--width", type=whole_number, help="image width in pixels")
    r.add_argument("--height", type=whole_number, help="image height in pixels")
    r.add_argument("--threads", type=whole_number, default=0,
                   help="worker threads (0: one per core; never more than the cores)")
    r.add_argument("--area-samples", type=whole_number,
                   help="shadow rays per area light sample")
    r.add_argument("--world-samples", type=whole_number,
                   help="shadow rays towards the world per shading point (a world that lights)")
    r.add_argument("--volume-steps", type=whole_number,
                   help="distances marched per ray segment in a scattering medium")
    r.add_argument("--time-samples", type=whole_number,
                   help="time slices of the shutter, at most, for a scene with motion")
    r.add_argument("--adaptive", type=decimal_number, metavar="THRESHOLD",
                   help="adaptive anti-aliasing: refine pixels whose samples differ by more")
    r.add_argument("--max-samples", type=whole_number,
                   help="samples per refined pixel (--adaptive)")
    r.add_argument("--preset", choices=PRESET_NAMES,
                   help="quality preset (docs/accuracy.md); the flags above override it")
    r.add_argument("--target-error", type=positive_real("--target-error", upper=1.0),
                   metavar="RMSE", help="samples enough for this RMSE (display units, e.g. "
                   "0.01), predicted and then refined while rendering")
    r.add_argument("--time-budget", type=positive_real("--time-budget"), metavar="SECONDS",
                   help="as many samples as fit in this many seconds")
    r.add_argument("--memory-limit", type=memory_size, metavar="SIZE",
                   help="peak memory the render may use, e.g. 8G (default: 75%% of RAM)")
    r.add_argument("--time-limit", type=positive_real("--time-limit"), metavar="SECONDS",
                   help="refuse, before tracing, a render whose estimated rays take longer "
                   "(default: refuse only what would take over 8 hours on one thread)")
    r.add_argument("--allow-outside-paths", action="store_true",
                   help="let the scene read textures outside its own folder")
    r.add_argument("--no-predict", action="store_true",
                   help="render at once, without the pilot that predicts time and error "
                   "first (a few percent of a render; more of a tiny one)")
    r.add_argument("--quiet", action="store_true", help="no progress bar")


class ProgressBar:
    def __init__(self, stream=sys.stderr, width: int = 40):
        self.stream, self.width, self.start = stream, width, time.perf_counter()

    def __call__(self, done: int, total: int) -> None:
        filled = int(self.width * done / total)
        elapsed = time.perf_counter() - self.start
        self.stream.write(f"\r[{'#' * filled}{'.' * (self.width - filled)}] "
                          f"{100 * done / total:5.1f}%  {elapsed:6.1f}s")
        if done == total:
            self.stream.write("\n")
        self.stream.flush()


def settings_from_args(file_defaults: dict, args) -> RenderSettings:
    """The scene file's settings, then the preset (applied by core.preset_settings, as the
    API and Blender do), then each flag given."""
    known = {f.name for f in fields(RenderSettings)}
    values = {k: v for k, v in file_defaults.items() if k in known}
    if args.preset:
        values = asdict(preset_settings(args.preset, RenderSettings(**values)))
    for name, value in (("samples", args.samples), ("max_depth", args.max_depth),
                        ("area_samples", args.area_samples),
                        ("world_samples", getattr(args, "world_samples", None)),
                        ("volume_steps", getattr(args, "volume_steps", None)),
                        ("time_samples", getattr(args, "time_samples", None)),
                        ("adaptive_threshold", args.adaptive),
                        ("max_samples", args.max_samples),
                        ("memory_limit", getattr(args, "memory_limit", None)),
                        ("time_limit", getattr(args, "time_limit", None)),
                        ("target_error", getattr(args, "target_error", None)),
                        ("time_budget", getattr(args, "time_budget", None))):
        if value is not None:
            values[name] = value
    values["threads"] = args.threads
    return RenderSettings(**values)


# -- inputs and outputs: core/io/pathcheck.py checks every path ------------------------------
IMAGE_TYPES = (".png", ".npy")


def image_outputs(args) -> list[Output]:
    """-o and --linear as the outputs they name (the distributed command adds --passes)."""
    outputs = [Output("-o", args.output, IMAGE_TYPES, "image")]
    if args.linear:
        outputs.append(Output("--linear", args.linear, (".npy",), "linear image"))
    return outputs


def check_scene_file(text: str) -> Path:
    """Before reading: a regular file, so that a FIFO or a device never blocks the read."""
    check_input_file(text, "the scene file (.json)")
    return Path(text)


def write_all(image, outputs: list[Path]) -> bool:
    """Write every output; one that fails is saved elsewhere and said so. True if all went."""
    ok = True
    for out in outputs:
        try:
            write_image(image, out)
        except OSError as exc:
            ok = False
            try:
                instead = f"the image was saved to {rescue_image(image, out)} instead"
            except OSError as again:
                instead = f"nor could it be saved in the temporary folder ({again.strerror})"
            print(f"error: {shown(out)}: cannot be written ({os_phrase(exc)}); {instead}",
                  file=sys.stderr)
    return ok


def _nonfinite_report(stats: dict) -> str | None:
    count = stats.get("nonfinite_pixels", 0)
    if not count:
        return None
    first = stats.get("first_nonfinite_pixel")
    where = f", the first at pixel (x, y) = {tuple(first)}" if first is not None else ""
    return (f"{count:,} pixels had non-finite radiance (overflow: a light power or colour "
            f"too large?){where}; they were written black")


# -- the command -----------------------------------------------------------------------------
def _show_warning(message, category, filename, lineno, file=None, line=None) -> None:
    print(f"warning: {message}", file=sys.stderr)


# What ran out of memory, by the stage it happened in, and the knob to lower for each.
_STAGE_FIX = {
    "loading": "while loading the scene: lower its meshes' or generators' resolution or "
               "its textures' size",
    "rendering": "while rendering (the BVH, the film or rays in flight): lower the "
                 "triangle count, the resolution, samples, area_samples or threads, or give "
                 "a lower --memory-limit so that the chunk size shrinks",
    "writing": "while writing the image: lower the resolution",
}


class Stage:
    """The stage a command is in, for the one line an out-of-memory error prints."""
    now = "rendering"

    @classmethod
    def message(cls) -> str:
        return f"error: out of memory {_STAGE_FIX.get(cls.now, _STAGE_FIX['rendering'])}"


@contextlib.contextmanager
def warnings_as_lines():
    """Each warning as one `warning:` line, as every command prints them."""
    with warnings.catch_warnings():
        warnings.simplefilter("always")
        # NumPy's word for a float32 overflow; the non-finite pixel report says it better.
        warnings.filterwarnings("ignore", "overflow encountered", RuntimeWarning)
        warnings.showwarning = _show_warning
        yield


def run_render(args) -> int:
    with warnings_as_lines():
        try:
            return _render(args)
        except (SceneError, SettingsError, ValueError) as exc:
            print(f"error: {exc}", file=sys.stderr)
        except MemoryError:
            print(Stage.message(), file=sys.stderr)
        return 2


def apply_resolution(scene, args) -> None:
    """--width and --height over the scene's own (0 is refused by the camera, not ignored)."""
    if args.width is not None or args.height is not None:
        cam = scene.camera
        scene.camera = cam.with_resolution(cam.width if args.width is None else args.width,
                                           cam.height if args.height is None else args.height)


def _render(args) -> int:
    scene_path = check_scene_file(args.scene)
    outputs = image_outputs(args)
    check_outputs(outputs, [("the scene file", scene_path)])      # before the long load
    Stage.now = "loading"
    scene, defaults = load_scene_with_settings(scene_path,
                                               allow_outside=args.allow_outside_paths)
    check_outputs(outputs, scene_inputs(scene, scene_path))        # and its textures
    apply_resolution(scene, args)
    settings = settings_from_args(defaults, args)
    Stage.now = "rendering"
    result = render_predicted(scene, settings, args.quiet, predict=not args.no_predict)
    Stage.now = "writing"
    written = write_all(result.image, [out.path for out in outputs])
    problem = _nonfinite_report(result.stats)
    if problem:
        print(f"error: {problem}", file=sys.stderr)
    if not written or problem:
        return 2
    s = result.stats
    rays = ", ".join(f"{k} {v:,}" for k, v in s["rays"].items())
    print(f"{shown(args.output)}: {scene.camera.width}x{scene.camera.height}, "
          f"{s['seconds']['total']:.2f} s, rays: {rays}", file=sys.stderr)
    print(f"time {time_split_text(s)}", file=sys.stderr)
    print(prediction_report(s), file=sys.stderr)
    return 0


# The one pass the CLI reads besides the image: the error, for the estimated RMSE. Every
# optional pass costs film memory that a fresh process touches page by page: at 1920x1080
# keeping them all took 0.5 s more (2.96 s against 2.42 s, 154k page faults against 107k).
CLI_PASSES = ("error",)


def render_predicted(scene, settings, quiet: bool, predict: bool = True):
    """The prediction first, on its own line; a render to a target makes its own."""
    say = lambda line: print(line, file=sys.stderr, flush=True)
    progress = None if quiet else ProgressBar()
    if settings.target_error or settings.time_budget:
        if not predict:
            raise SettingsError("--no-predict: --target-error and --time-budget are reached "
                                "through the prediction; leave one of them out")
        return render(scene, settings, progress=progress, notify=say, passes=CLI_PASSES)
    if not predict:
        return render(scene, settings, progress=progress, passes=CLI_PASSES)
    # The render is handed the pilot's BVH: a million triangles are built once, not twice;
    # and the pilot's freed memory, which it would otherwise touch anew.
    with allocator.held():
        pilot = run_pilot(scene, settings)
        before = prediction(scene, settings, pilot=pilot, built=True)
        say(before.line())
        result = render(scene, settings, progress=progress, geometry=pilot.geometry,
                        passes=CLI_PASSES)
    result.stats.update(predicted_seconds=before.seconds, predicted_rmse=before.rmse)
    return result


def prediction_report(stats: dict) -> str:
    """Predicted against measured, and the picture's own error estimate."""
    estimate = stats.get("estimated_rmse")
    error = "" if estimate is None else f"; estimated RMSE {estimate:.4f}"
    if stats.get("predicted_rmse") is not None:
        error += f" (predicted {stats['predicted_rmse']:.4f})"
    target = stats.get("target")
    passes = "" if not target else (f"; {sum(target['passes'])} samples in "
                                    f"{len(target['passes'])} pass(es), target "
                                    f"{'reached' if target['reached'] else 'not reached'}")
    predicted = ("" if stats.get("predicted_seconds") is None
                 else f"predicted {stats['predicted_seconds']:.2f} s, ")
    return f"{predicted}measured {stats['seconds']['total']:.2f} s{error}{passes}"
