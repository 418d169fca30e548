"""How the compiled kernels are compiled: `numba.njit(cache=True)` with the IEEE semantics
of plain Python floats (no fastmath), so they equal a pure-Python reference to rounding.

numba caches next to each module in `__pycache__` and, where that is not writable (an
installed site-packages owned by another user), in a user-wide cache directory;
`NUMBA_CACHE_DIR` overrides both. `NUMBA_DISABLE_JIT=1` runs the same functions as
plain Python. `app.core` compiles the control core with this decorator too.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from numba import njit

F = TypeVar("F", bound=Callable[..., Any])


def kernel(fn: F) -> F:
    """Compile `fn` in nopython mode, cached on disk, Python float semantics."""
    compile_kernel = njit(cache=True, nogil=True, error_model="numpy")
    return compile_kernel(fn)  # type: ignore[return-value]  # a Dispatcher, called as fn is
