"""Small scenes and comparisons shared by the distributed tests."""
from pathlib import Path

import numpy as np

import core

ROOT = Path(__file__).resolve().parents[2]
# Adaptive anti-aliasing on, so that tiles only match with the halo; shallow and few
# samples, so that a 2-core machine gets through the directory in minutes.
ADAPTIVE = dict(samples=1, adaptive_threshold=0.05, max_samples=4, max_depth=3, threads=1)


def three_spheres(width: int, height: int) -> core.Scene:
    scene = core.load_scene(ROOT / "scenes" / "three_spheres.json")
    scene.camera = scene.camera.with_resolution(width, height)
    return scene


def write_frames(folder: Path, count: int, width: int = 64, height: int = 48) -> list[Path]:
    """`count` bundles of three_spheres with the clay sphere rising frame by frame."""
    scene = three_spheres(width, height)
    settings = core.RenderSettings(**{**ADAPTIVE, "threads": 0})
    bundles = []
    for frame in range(1, count + 1):
        scene.spheres[0].center[2] = 1.0 + 0.25 * frame
        bundles.append(core.save_bundle(scene, folder / f"frame_{frame:04d}.whitted", settings,
                                        frame=frame))
    return bundles


def assert_same_render(image, passes, expected_image, expected_passes) -> None:
    """Bit for bit: the image and every pass."""
    assert np.array_equal(image, expected_image)
    assert set(passes) == set(expected_passes)
    for name, values in expected_passes.items():
        assert values.dtype == passes[name].dtype, name
        assert np.array_equal(passes[name], values), name


def assert_pngs_equal_serial(bundles: list[Path], outputs: Path, pattern: str) -> None:
    """Each bundle's PNG in `outputs` (pattern with {frame}) has the bytes of a serial render."""
    from core.distributed.jobs import render_bundle
    from core.scene.image import write_image
    for frame, folder in enumerate(bundles, start=1):
        serial = write_image(render_bundle(folder).image, outputs / f"serial_{frame}.png")
        farm = outputs / pattern.format(frame=frame)
        assert farm.read_bytes() == serial.read_bytes(), farm
