"""Command line: python -m core render scene.json -o out.png [options]."""
from __future__ import annotations

import argparse
import sys
import time
from dataclasses import fields

from .distributed_cli import add_distributed_command, run_distributed
from .errors import SceneError, SettingsError
from .image import write_image
from .presets import PRESET_NAMES, PRESETS
from .render import render
from .scenefile import load_scene_with_settings
from .settings import RenderSettings
from .stats import time_split_text


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="python -m core", description="Whitted ray tracer")
    sub = p.add_subparsers(dest="command", required=True)
    r = sub.add_parser("render", help="render a scene file")
    r.add_argument("scene", help="scene file (.json, see docs/scene-format.md)")
    r.add_argument("-o", "--output", required=True,
                   help="image to write: .png (sRGB, 8 bit) or .npy (linear float32 RGBA)")
    r.add_argument("--linear", help="also write the linear image here (.npy)")
    r.add_argument("--samples", type=int, help="camera samples per pixel")
    r.add_argument("--max-depth", type=int, help="reflection/refraction bounces")
    r.add_argument("--width", type=int, help="image width in pixels")
    r.add_argument("--height", type=int, help="image height in pixels")
    r.add_argument("--threads", type=int, default=0, help="worker threads (0: one per core)")
    r.add_argument("--area-samples", type=int, help="shadow rays per area light sample")
    r.add_argument("--adaptive", type=float, metavar="THRESHOLD",
                   help="adaptive anti-aliasing: refine pixels whose samples differ by more")
    r.add_argument("--max-samples", type=int, help="samples per refined pixel (--adaptive)")
    r.add_argument("--preset", choices=PRESET_NAMES,
                   help="quality preset (docs/accuracy.md); the flags above override it")
    r.add_argument("--quiet", action="store_true", help="no progress bar")
    add_distributed_command(sub)
    return p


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


def _settings(file_defaults: dict, args) -> RenderSettings:
    known = {f.name for f in fields(RenderSettings)}
    values = {k: v for k, v in file_defaults.items() if k in known}
    if args.preset:
        values.update(PRESETS[args.preset])
    for name, value in (("samples", args.samples), ("max_depth", args.max_depth),
                        ("area_samples", args.area_samples),
                        ("adaptive_threshold", args.adaptive),
                        ("max_samples", args.max_samples)):
        if value is not None:
            values[name] = value
    values["threads"] = args.threads
    return RenderSettings(**values)


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.command == "distributed":
        return run_distributed(args)
    try:
        scene, defaults = load_scene_with_settings(args.scene)
        if args.width is not None or args.height is not None:
            cam = scene.camera
            scene.camera = cam.with_resolution(cam.width if args.width is None else args.width,
                                               cam.height if args.height is None else args.height)
        settings = _settings(defaults, args)
        result = render(scene, settings, progress=None if args.quiet else ProgressBar())
        write_image(result.image, args.output)
        if args.linear:
            write_image(result.image, args.linear)
    except (SceneError, SettingsError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    s = result.stats
    rays = ", ".join(f"{k} {v:,}" for k, v in s["rays"].items())
    print(f"{args.output}: {scene.camera.width}x{scene.camera.height}, "
          f"{s['seconds']['total']:.2f} s, rays: {rays}", file=sys.stderr)
    print(f"time {time_split_text(s)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
