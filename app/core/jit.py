"""How the core's kernels are compiled, and where the compiled code is cached.

`kernel` is `numba.njit(cache=True)` with the IEEE semantics of plain Python
floats (no fastmath: the results equal the pure-Python reference to rounding).
numba caches next to the module in `__pycache__` and, where that is not
writable (an installed site-packages owned by another user), in a user-wide
cache directory; `NUMBA_CACHE_DIR` overrides both.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any, TypeVar

from numba import njit

F = TypeVar("F", bound=Callable[..., Any])

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")


def kernel(fn: F) -> F:
    """Compile `fn` in nopython mode, cached on disk, Python float semantics."""
    return njit(cache=True, nogil=True, error_model="numpy")(fn)  # type: ignore[return-value]


_announced = False


def announce_compilation(stream=None) -> None:
    """Print the one-line first-run notice once per process (to stderr by default)."""
    global _announced
    if _announced or JIT_DISABLED:
        return
    _announced = True
    print("compiling the control core (first run only)...", file=stream or sys.stderr,
          flush=True)
