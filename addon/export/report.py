"""What the export could not map exactly, said once per material or object, never silently."""
from __future__ import annotations


class ExportCancelled(Exception):
    """The user pressed Esc while the scene was being exported."""


class ExportReport:
    def __init__(self):
        self.warnings: list[str] = []
        self._seen: set[tuple[str, str]] = set()
        self._said: list[tuple[str, str]] = []       # (owner, message) as said, in order
        self._held: dict[str, dict[str, str]] = {}

    def warn(self, owner: str, message: str) -> None:
        """Record `message` about `owner` (e.g. "material 'Glass'"), once per owner."""
        key = (owner, message)
        if key not in self._seen:
            self._seen.add(key)
            self._said.append(key)
            self.warnings.append(f"{owner}: {message}")

    def merge(self, other: "ExportReport") -> None:
        """Say what `other` (the report of a trial that is kept) said and holds."""
        for owner, message in other._said:
            self.warn(owner, message)
        for condition, lines in other._held.items():
            for owner, message in lines.items():
                self.hold(condition, owner, message)

    def hold(self, condition: str, owner: str, message: str) -> None:
        """Keep a line about `owner` until the export knows whether `condition` holds
        (release() says so): e.g. "lit", a highlight that only lights can show. One line
        per owner and condition, the first one held, however many instances ask."""
        self._held.setdefault(condition, {}).setdefault(owner, message)

    def release(self, condition: str, holds: bool) -> None:
        """Report the lines held on `condition` if it holds; drop them otherwise."""
        for owner, message in self._held.pop(condition, {}).items():
            if holds:
                self.warn(owner, message)


class CancelPoll:
    """Calls a (possibly slow) cancel test at most every `every` ticks of an export loop."""

    def __init__(self, test_break=None, every: int = 64):
        self._test = test_break
        self._every = every
        self._ticks = 0

    def tick(self) -> None:
        self._ticks += 1
        if self._test is not None and self._ticks % self._every == 0 and self._test():
            raise ExportCancelled()

    def now(self) -> None:
        """Poll at once, before a step that is slow on its own (reading a big mesh)."""
        if self._test is not None and self._test():
            raise ExportCancelled()
