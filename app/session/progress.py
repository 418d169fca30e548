"""The headless run's progress on stderr.

On a terminal: one line redrawn in place (at most `redraw_hz` times a second of
wall time). Elsewhere (a log file, CI): a plain line at every 10 % of the run,
so a log gets ten lines, not one segment per simulated second.
"""

from __future__ import annotations

import sys
import time
from typing import TextIO

BAR_WIDTH = 30
LOG_STEP = 0.1          # fraction of the run between two log lines


class ProgressBar:
    """`update(t, duration)` as the run advances [s of session time]; `close()` at the end."""

    def __init__(self, stream: TextIO | None = None, tty: bool | None = None,
                 redraw_hz: float = 10.0) -> None:
        self.stream = sys.stderr if stream is None else stream
        self.tty = self.stream.isatty() if tty is None else tty
        self.min_gap_s = 1.0 / redraw_hz
        self._last_draw = -float("inf")
        self._logged = -1            # last 10 % step written (not a terminal)
        self._drawn = False

    def update(self, t: float, duration: float) -> None:
        frac = min(max(t / duration, 0.0), 1.0) if duration > 0 else 1.0
        if self.tty:
            now = time.monotonic()
            if now - self._last_draw >= self.min_gap_s or frac >= 1.0:
                self._last_draw = now
                done = int(round(BAR_WIDTH * frac))
                self._write(f"\r  [{'#' * done}{'.' * (BAR_WIDTH - done)}] "
                            f"{t:6.1f} / {duration:g} s")
                self._drawn = True
            return
        step = int(frac / LOG_STEP + 1e-9)
        if step > self._logged:
            self._logged = step
            self._write(f"  {100 * step * LOG_STEP:3.0f} %  {t:.1f} / {duration:g} s\n")

    def close(self) -> None:
        """End the redrawn line (a terminal); nothing to do for a log."""
        if self.tty and self._drawn:
            self._write("\n")
            self._drawn = False

    def _write(self, text: str) -> None:
        self.stream.write(text)
        self.stream.flush()
