"""Where a scene file may reach: paths inside its own folder, unless the user says otherwise.

A scene is data from anyone; without this, a texture path could read any image the user
can read (an absolute path, '../', or a symlink out) into a render they then share.
"""
from __future__ import annotations

from pathlib import Path

from ..errors import SceneError

OUTSIDE_HINT = ("pass --allow-outside-paths (API: load_scene(..., allow_outside=True)) to "
                "allow it")


def confined(base: Path, relative: str, where: str, allow_outside: bool) -> Path:
    """`relative` resolved against the scene's folder `base`; SceneError if it leaves it.

    Decided from the path and the symlinks on it before the file is opened, and the same
    way whether the file exists or not, so the answer reveals nothing about the disk."""
    if "\x00" in relative:
        raise SceneError(f"{where}: path contains a NUL character")
    path = Path(relative)
    if allow_outside:
        return path if path.is_absolute() else base / path
    if path.is_absolute() or path.drive:
        raise SceneError(f"{where}: {relative!r} is an absolute path; texture paths are "
                         f"relative to the scene file's folder ({OUTSIDE_HINT})")
    root = base.resolve()
    target = (root / path).resolve()
    if target != root and root not in target.parents:
        raise SceneError(f"{where}: {relative!r} leads outside the scene file's folder "
                         f"{str(root)!r} (through '..' or a symlink; {OUTSIDE_HINT})")
    return target
