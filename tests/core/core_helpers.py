"""Helpers shared by the core tests (no Blender here)."""
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "support"))   # brute_force, the reference intersector

import core  # noqa: E402


def top_down_camera(size=4.0, pixels=32, height=5.0, center=(0.0, 0.0)):
    """An orthographic camera looking straight down at the z = 0 plane."""
    cx, cy = center
    return core.Camera(position=(cx, cy, height), forward=(0, 0, -1), up=(0, 1, 0),
                       projection="orthographic", ortho_height=size, width=pixels,
                       height=pixels)


def pixel_centres_on_floor(camera):
    """World xy of each pixel centre of a top_down_camera, shape (H, W, 2)."""
    w, h = camera.width, camera.height
    half = camera.ortho_height / 2
    xs = (2 * (np.arange(w) + 0.5) / w - 1) * half * w / h + camera.position[0]
    ys = (1 - 2 * (np.arange(h) + 0.5) / h) * half + camera.position[1]
    return np.stack(np.meshgrid(xs, ys, indexing="xy"), axis=-1)


def three_spheres(width=64, height=48):
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(width, height)
    return scene
