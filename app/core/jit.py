"""How the core's kernels are compiled (`sim.jit.kernel`: the simulated sensors share
it), and the one-line notice while the first run compiles them."""

from __future__ import annotations

import os
import sys

from sim.jit import kernel

__all__ = ["JIT_DISABLED", "announce_compilation", "kernel"]

JIT_DISABLED = os.environ.get("NUMBA_DISABLE_JIT", "0") not in ("", "0")


_announced = False


def announce_compilation(stream=None) -> None:
    """Print the one-line first-run notice once per process (to stderr by default)."""
    global _announced
    if _announced or JIT_DISABLED:
        return
    _announced = True
    print("compiling the control core (first run only)...", file=stream or sys.stderr,
          flush=True)
