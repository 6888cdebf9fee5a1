"""docs/performance.md is written by more than one benchmark: each owns a marked section."""
from __future__ import annotations

from pathlib import Path


def update_section(path: Path, name: str, lines: list[str], title: str = "# Performance") -> None:
    """Replace the section `name` of the Markdown file at `path` (append it if new)."""
    begin, end = f"<!-- begin {name} -->", f"<!-- end {name} -->"
    block = "\n".join([begin, *lines, end])
    text = path.read_text() if path.exists() else f"{title}\n"
    if begin in text and end in text:
        head, rest = text.split(begin, 1)
        tail = rest.split(end, 1)[1]
        text = head + block + tail
    else:
        text = text.rstrip("\n") + "\n\n" + block + "\n"
    path.write_text(text)
