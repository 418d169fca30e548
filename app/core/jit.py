"""How the core's kernels are compiled (`sim.jit.kernel`: the simulated sensors share
it), and the one-line notice while the first run compiles them."""

from __future__ import annotations

import os
import sys
from typing import Any, TextIO

from sim.jit import kernel

__all__ = ["JIT_DISABLED", "announce_compilation", "kernel"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")


_checked = False


def compiled_on_disk() -> bool:
    """Whether the tick's kernel is in numba's on-disk cache for the current source."""
    from app.core import tick

    dispatcher: Any = tick.period   # numba's; `sim.jit.kernel` types it as the Python function
    try:  # numba's cache index: empty when missing or made from other source
        return bool(dispatcher._cache._cache_file._load_index())  # noqa: SLF001
    except (AttributeError, OSError):  # another numba layout: assume it must compile
        return False


def announce_compilation(stream: TextIO | None = None) -> bool:
    """Print "compiling the control core (first run only)" once per process, to stderr by
    default, when the kernels are not cached yet; True when it printed."""
    global _checked
    if _checked or JIT_DISABLED:
        return False
    _checked = True
    if compiled_on_disk():
        return False
    print("compiling the control core (first run only)...", file=stream or sys.stderr,
          flush=True)
    return True
