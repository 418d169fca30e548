"""SIGINT and SIGTERM during a long command: stop at a clean point, keep what was recorded.

`catch_interrupts()` replaces the two handlers (main thread only) with one that
only notes the signal; the work calls `check()` at points where stopping is
safe (after a whole haptic tick), which raises `Interrupted`. The command then
takes the device to its safe state, writes what it has and exits with
128 + the signal number (130 for SIGINT, 143 for SIGTERM), as shells expect.
The handlers stay until the outputs are written, so a second Ctrl-C cannot cut
a file in half; the previous handlers come back on exit.
"""

from __future__ import annotations

import contextlib
import signal
import threading
from collections.abc import Iterator
from types import FrameType

from app.errors import Interrupted

SIGNALS = (signal.SIGINT, signal.SIGTERM)


class InterruptFlag:
    """The first SIGINT/SIGTERM received, if any."""

    def __init__(self) -> None:
        self.signum: int | None = None

    def _note(self, signum: int, frame: FrameType | None) -> None:
        if self.signum is None:
            self.signum = signum

    def check(self, t: float) -> None:
        """Raise `Interrupted` at session time `t` [s] when a signal came."""
        if self.signum is not None:
            raise Interrupted(self.signum, t)


@contextlib.contextmanager
def catch_interrupts() -> Iterator[InterruptFlag]:
    flag = InterruptFlag()
    if threading.current_thread() is not threading.main_thread():
        yield flag  # only the main thread may set handlers; there, signals stay as they were
        return
    previous = {s: signal.signal(s, flag._note) for s in SIGNALS}  # noqa: SLF001
    try:
        yield flag
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)
