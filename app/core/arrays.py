"""The one conversion every caller of a kernel needs: a float64, C-contiguous, writable
array (numba compiles one variant per array type; a readonly or strided view would
compile another)."""

from __future__ import annotations

import numpy as np


def f64(x) -> np.ndarray:
    """x as such an array, without a copy when it already is one."""
    if (type(x) is np.ndarray and x.dtype == np.float64 and x.flags.c_contiguous
            and x.flags.writeable):
        return x
    return np.array(x, dtype=float)
