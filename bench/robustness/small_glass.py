"""The small-glass picture of docs/robustness.md: a glass sphere of radius 1e-4 in front
of a checker wall, at the origin and at x = 1e3 (tests/core/hard_cases/test_small_glass.py's
scene), rendered by this checkout and, for comparison, by another one (an older commit):

    .venv/bin/python bench/robustness/small_glass.py --before /path/to/old/checkout

writes docs/images/robustness-small-glass.png (origin | 1e3 before | 1e3 now) and prints
the share of pixels off by more than 0.016 in sRGB against the origin.
"""
from __future__ import annotations

import argparse
import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "tests" / "core" / "hard_cases" / "test_small_glass.py"


def render_here(center_x: float, radius: float, pixels: int) -> np.ndarray:
    """sRGB render by whichever `core` is first on sys.path."""
    sys.path.insert(1, str(ROOT / "tests" / "core"))
    spec = importlib.util.spec_from_file_location("small_glass_scene", SCENE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    scene = module.glass_sphere_scene((center_x, 0, 0), radius, pixels)
    return module.srgb(module.render(scene, max_depth=6).image)


def render_with(checkout: Path, center_x: float, radius: float, pixels: int) -> np.ndarray:
    # This file is loaded by its path, so that `core` is the other checkout's (first on
    # sys.path) and no `bench` package of that checkout stands in for this one.
    code = (f"import sys, importlib.util; sys.path.insert(0, {str(checkout)!r}); "
            f"spec = importlib.util.spec_from_file_location('small_glass', "
            f"{str(Path(__file__).resolve())!r}); "
            "small_glass = importlib.util.module_from_spec(spec); "
            "spec.loader.exec_module(small_glass); import numpy as np; "
            f"np.save(sys.stdout.buffer, small_glass.render_here({center_x}, {radius}, "
            f"{pixels}))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, check=True)
    import io
    return np.load(io.BytesIO(out.stdout))


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--before", type=Path, required=True)
    parser.add_argument("--radius", type=float, default=1e-4)
    parser.add_argument("--pixels", type=int, default=128)
    args = parser.parse_args()
    origin = render_with(ROOT, 0.0, args.radius, args.pixels)
    before = render_with(args.before, 1e3, args.radius, args.pixels)
    now = render_with(ROOT, 1e3, args.radius, args.pixels)
    off = lambda image: float((np.abs(image - origin) > 0.016).any(axis=-1).mean())
    from PIL import Image
    strip = np.concatenate([origin, before, now], axis=1)
    out = ROOT / "docs" / "images" / "robustness-small-glass.png"
    Image.fromarray((np.clip(strip, 0, 1) * 255).round().astype(np.uint8)).save(out)
    print(json.dumps({"radius": args.radius, "off_before": off(before), "off_now": off(now),
                      "image": str(out.relative_to(ROOT))}))


if __name__ == "__main__":
    main()
