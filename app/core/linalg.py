"""Small dense linear algebra for the kernels (6x6 systems at 1 kHz).

numba's `np.linalg` needs SciPy's LAPACK; these few lines need nothing and
handle the sizes the core uses. Gaussian elimination with partial pivoting, as
LAPACK's getrf/getrs do; a zero pivot gives non-finite results, which the
callers check (a singular Jacobian or mass matrix).
"""

from __future__ import annotations

import numpy as np

from app.core.jit import kernel


@kernel
def _eliminate(work: np.ndarray, x: np.ndarray) -> None:
    """Solve the augmented system work = [a | b] (n, n + 1) in place into x (n,)."""
    n = x.shape[0]
    for k in range(n):
        p = k
        big = abs(work[k, k])
        for i in range(k + 1, n):
            if abs(work[i, k]) > big:
                big = abs(work[i, k])
                p = i
        if p != k:
            for j in range(k, n + 1):
                tmp = work[k, j]
                work[k, j] = work[p, j]
                work[p, j] = tmp
        pivot = work[k, k]
        for i in range(k + 1, n):
            f = work[i, k] / pivot
            if f != 0.0:
                for j in range(k + 1, n + 1):
                    work[i, j] -= f * work[k, j]
    for i in range(n - 1, -1, -1):
        acc = work[i, n]
        for j in range(i + 1, n):
            acc -= work[i, j] * x[j]
        x[i] = acc / work[i, i]


@kernel
def solve(a: np.ndarray, b: np.ndarray, x: np.ndarray, work: np.ndarray) -> None:
    """x = a^-1 b for a square a (n, n) and b (n,); work: (n, n + 1) scratch."""
    _augment(a, b, work, False)
    _eliminate(work, x)


@kernel
def solve_transposed(a: np.ndarray, b: np.ndarray, x: np.ndarray, work: np.ndarray) -> None:
    """x = a^-T b (the leg forces tau = J^-T F) without forming a.T."""
    _augment(a, b, work, True)
    _eliminate(work, x)


@kernel
def _augment(a: np.ndarray, b: np.ndarray, work: np.ndarray, transposed: bool) -> None:
    """work = [a | b], or [a^T | b]."""
    n = b.shape[0]
    for i in range(n):
        for j in range(n):
            work[i, j] = a[j, i] if transposed else a[i, j]
        work[i, n] = b[i]


@kernel
def matvec(a: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """out = a v for a (m, n), v (n,)."""
    for i in range(a.shape[0]):
        acc = 0.0
        for j in range(a.shape[1]):
            acc += a[i, j] * v[j]
        out[i] = acc


@kernel
def matvec_transposed(a: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """out = a^T v for a (m, n), v (m,)."""
    for j in range(a.shape[1]):
        acc = 0.0
        for i in range(a.shape[0]):
            acc += a[i, j] * v[i]
        out[j] = acc
