"""Where a scene file may reach: paths inside its own folder, unless the user says otherwise.

A scene is data from anyone; without this, a texture path could read any image the user
can read (an absolute path, '../', or a symlink out) into a render they then share. What
a path may lead to is core/io/pathcheck.py's to say: a texture must be a regular file.
"""
from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

from ..errors import SceneError
from .pathcheck import file_kind, name_problem, os_phrase

OUTSIDE_HINT = ("pass --allow-outside-paths (API: load_scene(..., allow_outside=True)) to "
                "allow it")


def confined(base: Path, relative: str, where: str, allow_outside: bool) -> Path:
    """`relative` resolved against the scene's folder `base`; SceneError if it leaves it,
    or if reading what it names would block or never end (a FIFO, a device, a loop).

    Confinement is decided from the path and the symlinks on it before the file is opened,
    and the same way whether the file exists or not, so the answer reveals nothing about
    the disk; only a path allowed to be read is then asked what it is."""
    problem = name_problem(relative)
    if problem:
        raise SceneError(f"{where}: {problem}")
    path = Path(relative)
    if allow_outside:
        target = path if path.is_absolute() else base / path
    else:
        target = _inside(base, path, relative, where)
    _check_texture_file(target, relative, where)
    return target


def _inside(base: Path, path: Path, relative: str, where: str) -> Path:
    if path.is_absolute() or path.drive:
        raise SceneError(f"{where}: {relative!r} is an absolute path; texture paths are "
                         f"relative to the scene file's folder ({OUTSIDE_HINT})")
    try:
        root = base.resolve()
        target = (root / path).resolve()
    except RuntimeError:                # Python 3.11's word for a symlink loop
        raise SceneError(f"{where}: {relative!r}: a symlink on the path loops back on "
                         f"itself; fix or remove that link") from None
    if target != root and root not in target.parents:
        raise SceneError(f"{where}: {relative!r} leads outside the scene file's folder "
                         f"{str(root)!r} (through '..' or a symlink; {OUTSIDE_HINT})")
    return target


def _check_texture_file(target: Path, relative: str, where: str) -> None:
    """Refuse what opening would wait on forever (a FIFO) or what reading never finishes
    (a device such as /dev/zero), a symlink loop and an over-long name. A missing file, a
    folder or one that cannot be read are left to the texture reader, which fails at once
    and renders magenta with one warning for all of them, so that a scene cannot tell
    which of them it met."""
    try:
        mode = os.stat(target).st_mode
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.ENAMETOOLONG):
            raise SceneError(f"{where}: {relative!r}: {os_phrase(exc)}") from None
        return
    if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        raise SceneError(f"{where}: {relative!r} is {file_kind(mode)}, not an image file "
                         f"(reading it would block or never end); give the image file itself")
