"""The one place that checks the paths a command reads and writes, before it opens them.

`python -m core render` and `distributed`, the bundle functions (core/io/bundle.py), texture
paths in scene files (core/io/paths.py) and the add-on's bundle export all come here, so
that each kind of bad path is refused alike everywhere, in one line that names the path and
the fix:

- a name or path longer than the file system takes (ENAMETOOLONG), a NUL or text that
  cannot be a file name, a symlink loop (ELOOP) anywhere on the path;
- where a file is read: anything but a regular file (a folder; a FIFO, whose open() would
  wait forever for a writer; a device such as /dev/zero, which never ends);
- where a file is written: a folder, a device, a name ending in '/', a folder that cannot
  be written, and any output that is one of the command's inputs or another output (the
  same path, a symlink to it or a hard link).

Outputs are checked before any work, so that no render is thrown away for a bad name.
"""
from __future__ import annotations

import errno
import os
import stat
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import BinaryIO, Iterable

from .. import files
from ..errors import SceneError
from ..files import file_kind
from ..scene.material import ImageTexture

# POSIX's usual limits (Linux, macOS): a name of at most 255 bytes, a path below 4096.
NAME_MAX = 255
PATH_MAX = 4096
SEPARATORS = tuple({os.sep, os.altsep} - {None})


class PathRefused(SceneError):
    """A path that must not be read or written as asked; the message names it and the fix."""


@dataclass(frozen=True)
class Output:
    """A file a command will write: the flag that named it, the path as given, the file
    types it may have (lower-case suffixes) and what it holds, for messages."""
    flag: str
    text: str
    suffixes: tuple
    what: str = "image"

    @property
    def path(self) -> Path:
        return Path(self.text)


# -- words -----------------------------------------------------------------------------------
def shown(path) -> str:
    """The path as a message shows it: control characters escaped (a name must not clear
    the terminal or forge a line), an over-long one cut in the middle."""
    text = os.fspath(path)
    text = "".join(c if c.isprintable() else ascii(c)[1:-1] for c in text)
    if len(text) > 160:
        text = f"{text[:80]}...{text[-60:]} ({len(os.fspath(path)):,} characters)"
    return text


def os_phrase(exc: OSError) -> str:
    """An OSError in words that say what to do, for the errors a path itself causes."""
    if exc.errno == errno.ENAMETOOLONG:
        return (f"the name or path is too long for the file system (at most {NAME_MAX} "
                f"bytes a name, {PATH_MAX - 1} a path); give a shorter one")
    if exc.errno == errno.ELOOP:
        return "a symlink on the path loops back on itself; fix or remove that link"
    if exc.errno in (errno.EACCES, errno.EPERM):
        return "permission denied"
    return exc.strerror or str(exc)


def name_problem(text: str) -> str | None:
    """What makes `text` unusable as a path before the file system is asked, or None."""
    if "\x00" in text:
        return "the path contains a NUL character"
    try:
        raw = os.fsencode(text)
    except UnicodeEncodeError:
        return "the path is not text a file name can hold (a lone surrogate?); rename it"
    if len(raw) >= PATH_MAX:
        return (f"the path is {len(raw):,} bytes, more than the {PATH_MAX - 1:,} a file "
                f"system takes; give a shorter one")
    for sep in SEPARATORS:
        raw = raw.replace(os.fsencode(sep), b"/")
    longest = max(raw.split(b"/"), key=len)
    if len(longest) > NAME_MAX:
        return (f"a name on the path is {len(longest):,} bytes, more than the {NAME_MAX} a "
                f"file system takes; give a shorter one")
    return None


def _check_name(text: str) -> None:
    problem = name_problem(text)
    if problem:
        raise PathRefused(f"{shown(text)}: {problem}")


def _names_a_folder(text: str) -> bool:
    return len(text) > 1 and text.endswith(SEPARATORS)


# -- reading ---------------------------------------------------------------------------------
def check_input_file(path, what: str) -> os.stat_result:
    """`path` is a regular file (symlinks followed) that can be opened without blocking.
    `what` names it in messages: "the scene file (.json)"."""
    text = os.fspath(path)
    _check_name(text)
    if _names_a_folder(text):
        raise PathRefused(f"{shown(text)}: ends in {text[-1]!r}, which names a folder; give "
                          f"{what} itself")
    try:
        st = os.stat(text)
    except OSError as exc:
        raise PathRefused(f"{shown(text)}: cannot be read ({os_phrase(exc)})") from None
    if not stat.S_ISREG(st.st_mode):
        raise PathRefused(f"{shown(text)}: is {file_kind(st.st_mode)}, not a regular file; "
                          f"give {what} itself")
    return st


def is_folder(path) -> bool:
    """Whether `path` is a folder (symlinks followed); False for any path that is not one,
    or that cannot be asked about: check_input_file then says why."""
    try:
        return name_problem(os.fspath(path)) is None and stat.S_ISDIR(os.stat(path).st_mode)
    except (OSError, ValueError):
        return False


def open_regular(path, *, follow_links: bool = True) -> BinaryIO:
    """`path` opened for reading, refused unless it is a regular file. O_NONBLOCK: a FIFO
    opens at once (and is refused) instead of waiting forever for a writer."""
    try:
        return files.open_regular(path, follow_links=follow_links)
    except files.NotRegularFile as exc:
        raise PathRefused(f"{shown(path)}: is {file_kind(exc.mode)}, not a regular file") from None


def open_inside(folder: Path, name: str) -> tuple[BinaryIO, os.stat_result]:
    """The plain file `name` ('a' or 'a/b', already checked to hold no '..' or absolute
    part) inside `folder`, opened for reading, with its stat. Every part below `folder` is
    checked with lstat before opening and the file is opened without following a link,
    so that no symlink leads out. FileNotFoundError if it is not there; PathRefused if it
    is there but is not a plain file in plain folders."""
    parts = name.split("/")
    inner = folder
    for part in parts[:-1]:
        inner = inner / part
        mode = os.lstat(inner).st_mode
        if not stat.S_ISDIR(mode):
            raise PathRefused(f"{name}: {part} is {file_kind(mode)}, not a folder; a bundle "
                              f"holds plain files in plain folders only")
    path = inner / parts[-1]
    before = os.lstat(path)
    if not stat.S_ISREG(before.st_mode):
        raise PathRefused(f"{name}: is {file_kind(before.st_mode)}, not a regular file; a "
                          f"bundle holds plain files only")
    stream = open_regular(path, follow_links=False)
    after = os.fstat(stream.fileno())
    if (after.st_dev, after.st_ino) != (before.st_dev, before.st_ino):
        stream.close()
        raise PathRefused(f"{name}: changed while it was opened; copy the bundle again")
    return stream, after


# -- writing ---------------------------------------------------------------------------------
def check_output_file(output: Output, probed: set | None = None) -> None:
    """`output` can take a new file: a sane name of a type it may have, not a folder or a
    device, in a folder (there, or to be made) where this process may create files.
    `probed` holds the folders already found writable, so that many outputs in one folder
    cost one probe."""
    text = output.text
    _check_name(text)
    if _names_a_folder(text):
        raise PathRefused(f"{shown(text)}: ends in {text[-1]!r}, which names a folder; give "
                          f"{output.flag} a file name")
    mode = _mode_or_none(text)
    if mode is not None and stat.S_ISDIR(mode):
        raise PathRefused(f"{shown(text)}: is a folder; give a file name ending in "
                          f"{' or '.join(output.suffixes)}")
    _check_suffix(output)
    if mode is not None and not stat.S_ISREG(mode):
        raise PathRefused(f"{shown(text)}: is {file_kind(mode)}, not a regular file; give "
                          f"{output.flag} a file name")
    _check_can_create_in(Path(text), probed if probed is not None else set())


def _check_suffix(output: Output) -> None:
    suffix = output.path.suffix.lower()
    if suffix in output.suffixes:
        return
    if len(output.suffixes) == 1:
        raise PathRefused(f"{output.flag} {shown(output.text)}: the {output.what} is written "
                          f"as {output.suffixes[0]}")
    raise PathRefused(f"{shown(output.text)}: unknown {output.what} type {suffix!r}; use "
                      f"{' or '.join(output.suffixes)}")


def check_output_folder(path, fix: str) -> Path:
    """`path` is a folder, or can be made one, in which this process may create files; the
    path returned. `fix` ends a refusal: what to give instead."""
    text = os.fspath(path)
    _check_name(text)
    mode = _mode_or_none(text)
    if mode is not None and not stat.S_ISDIR(mode):
        raise PathRefused(f"{shown(text)}: is {file_kind(mode)}, not a folder; {fix}")
    folder = Path(text)
    _check_can_create_in(folder / "probe", set())
    return folder


def _mode_or_none(text: str) -> int | None:
    """The mode of what is at `text` (symlinks followed), None if nothing is (yet);
    PathRefused for a loop, an over-long name or a part of the path that is a file."""
    try:
        return os.stat(text).st_mode
    except FileNotFoundError:
        return None
    except NotADirectoryError:
        _nearest_folder(Path(text))             # names the part that is a file
        return None
    except OSError as exc:
        raise PathRefused(f"{shown(text)}: cannot be written ({os_phrase(exc)})") from None


def _nearest_folder(path: Path) -> Path:
    """The nearest folder above `path` that exists: where the new folders will be made."""
    for above in path.parents:
        try:
            mode = os.stat(above).st_mode
        except (FileNotFoundError, NotADirectoryError):
            continue
        except OSError as exc:
            raise PathRefused(f"{shown(path)}: cannot be written ({os_phrase(exc)})") from None
        if not stat.S_ISDIR(mode):
            raise PathRefused(f"{shown(path)}: {shown(above)} is not a folder")
        return above
    return Path(".")


def _check_can_create_in(path: Path, probed: set) -> None:
    """Create and remove a file in the folder that will hold `path`: permissions, a
    read-only mount or a pseudo file system (/proc) all show here, before any work."""
    folder = _nearest_folder(path)
    if folder in probed:
        return
    try:
        fd, probe = tempfile.mkstemp(prefix=".whitted-probe-", dir=folder)
    except OSError as exc:
        raise PathRefused(f"{shown(path)}: cannot write in {shown(folder)} "
                          f"({os_phrase(exc)})") from None
    os.close(fd)
    os.unlink(probe)
    probed.add(folder)


# -- outputs against inputs ------------------------------------------------------------------
def identity(path) -> tuple:
    """What writing `path` would replace: the file (device and inode: the same path, a
    symlink to it or a hard link all give it), or for a file not there yet its real path."""
    try:
        st = os.stat(path)
        return ("file", st.st_dev, st.st_ino)
    except (OSError, ValueError):
        return ("path", os.path.normcase(os.path.realpath(path)))


def same_file(a, b) -> bool:
    return identity(a) == identity(b)


def check_outputs(outputs: list[Output], inputs: Iterable[tuple[str, Path]]) -> None:
    """Before any work: every output writable, none an input, none named twice.
    `inputs` are (what, path): ("the scene file", scene.json), ..."""
    sources = {}
    for what, path in inputs:
        sources.setdefault(identity(path), (what, path))
    written: dict = {}
    probed: set = set()
    for out in outputs:
        check_output_file(out, probed)
        key = identity(out.path)
        if key in sources:
            what, source = sources[key]
            raise PathRefused(f"{shown(out.text)}: is the input {shown(source)} ({what}); "
                              f"refusing to write over it; give {out.flag} another name")
        if key in written:
            raise PathRefused(f"{shown(out.text)}: given as both {written[key].flag} and "
                              f"{out.flag}; give each output its own name")
        written[key] = out


def scene_inputs(scene, scene_path=None) -> list[tuple[str, Path]]:
    """Every file a loaded scene was read from: the scene file, each material's texture
    (images of shader programs too) and the world's environment texture."""
    inputs = [("the scene file", Path(scene_path))] if scene_path is not None else []
    for i, material in enumerate(scene.materials):
        label = f"the texture of material {material.name or i!r}"
        for texture in _images_of(material.texture):
            inputs.append((label, Path(texture.path)))
    env = scene.world.texture
    if env is not None and env.image.path:
        inputs.append(("the world texture", Path(env.image.path)))
    return inputs


def _images_of(texture) -> list:
    images = [texture] if isinstance(texture, ImageTexture) else list(
        getattr(texture, "images", ()))
    return [t for t in images if isinstance(t, ImageTexture) and t.path]
