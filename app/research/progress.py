"""A one-line progress bar: runs done and left, elapsed and estimated time to go."""

from __future__ import annotations

import time
from typing import TextIO


class ProgressBar:
    """stream: where the bar goes (None: nowhere); redrawn in place on a terminal."""

    def __init__(self, total: int, stream: TextIO | None, label: str = "runs",
                 already: int = 0) -> None:
        self.total, self.stream, self.label = total, stream, label
        self.done = already
        self._already = already
        self._t0 = time.monotonic()
        self._tty = stream is not None and stream.isatty()

    def line(self) -> str:
        elapsed = time.monotonic() - self._t0
        fresh = self.done - self._already
        left = self.total - self.done
        eta = f"{_clock(elapsed / fresh * left)}" if fresh else "?"
        width = 24
        full = int(width * self.done / self.total) if self.total else width
        return (f"[{'#' * full}{'.' * (width - full)}] {self.done}/{self.total} {self.label} "
                f"done, {left} left, {_clock(elapsed)} elapsed, ETA {eta}")

    def advance(self, n: int = 1) -> None:
        self.done += n
        if self.stream is None:
            return
        if self._tty:
            self.stream.write("\r" + self.line())
            if self.done >= self.total:
                self.stream.write("\n")
        else:
            self.stream.write(self.line() + "\n")
        self.stream.flush()


def _clock(seconds: float) -> str:
    s = int(round(seconds))
    if s >= 3600:
        return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"
    return f"{s // 60}:{s % 60:02d}"
