"""Reading input files so that no file can block the reader or make it read without end.

A path's kind is judged on the opened descriptor (fstat), never by a stat beforehand alone,
which a FIFO swapped in between would pass; O_NONBLOCK makes open() of a FIFO return at once
instead of waiting forever for a writer. Sizes are bounded by the bytes actually read, never
by st_size alone: a device, a FIFO or a file that grows while read says nothing true there.
"""
from __future__ import annotations

import os
import stat
from typing import BinaryIO

READ_BLOCK = 1 << 20
_KINDS = ((stat.S_ISREG, "a regular file"), (stat.S_ISDIR, "a folder"),
          (stat.S_ISFIFO, "a FIFO (named pipe)"), (stat.S_ISCHR, "a character device"),
          (stat.S_ISBLK, "a block device"), (stat.S_ISSOCK, "a socket"),
          (stat.S_ISLNK, "a symlink"))


def file_kind(mode: int) -> str:
    """What a file of st_mode `mode` is, in words: "a FIFO (named pipe)"."""
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


class NotRegularFile(OSError):
    """The path opened is not a regular file (its st_mode is kept to name what it is)."""

    def __init__(self, path, mode: int):
        super().__init__(f"{path}: not a regular file")
        self.mode = mode


class TooLarge(Exception):
    """More than `limit` bytes were there to read."""

    def __init__(self, limit: int):
        super().__init__(f"more than {limit:,} bytes")
        self.limit = limit


def open_regular(path, *, follow_links: bool = True) -> BinaryIO:
    """`path` opened for reading; NotRegularFile unless it is a regular file."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_BINARY", 0)
    if not follow_links:
        flags |= getattr(os, "O_NOFOLLOW", 0)
    fd = os.open(path, flags)
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise NotRegularFile(path, mode)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def read_at_most(stream: BinaryIO, limit: int) -> bytes:
    """Everything `stream` holds, or TooLarge as soon as more than `limit` bytes came: the
    memory used is the bytes read, at most limit + one block."""
    parts, total = [], 0
    while True:
        block = stream.read(min(READ_BLOCK, limit + 1 - total))
        if not block:
            return b"".join(parts)
        parts.append(block)
        total += len(block)
        if total > limit:
            raise TooLarge(limit)


def read_regular(path, limit: int) -> bytes:
    """The bytes of the regular file `path`, at most `limit` of them (NotRegularFile,
    TooLarge or OSError otherwise)."""
    with open_regular(path) as stream:
        return read_at_most(stream, limit)
