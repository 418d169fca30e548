"""Kernels of the velocity and disturbance estimators (thesis eq. 10-12).

Model per generalized axis (eq. 10): dx1 = x2, dx2 = u + x3, u = M_o^-1 (F - V_o - G_o).

- `linear_observer_step`: ESO1 (11) and ESO2 (12), both linear, integrated
  exactly over a period by the matrix H that `app.control.observers`
  discretizes once (u held over the period, x1 linear between samples).
  The state w (n + 3, 6), one column per axis: z (n rows), x1 at the previous
  tick, x1 now, u. H (n + 2, n + 3) gives z at the new tick and the outputs
  x2_hat, x3_hat.
- `filtered_difference_step`: NFTSMC's velocity, the backward-Euler filtered
  difference v_k = (X_k - X_k-1 + tau_v v_k-1) / (tau_v + dt); no x3_hat.
"""

from __future__ import annotations

import numpy as np

from app.core.jit import kernel


@kernel
def linear_observer_step(H: np.ndarray, w: np.ndarray, x1: np.ndarray, u: np.ndarray,
                         x2_hat: np.ndarray, x3_hat: np.ndarray) -> None:
    """Advance to the measurement x1 (6,) with u (6,) applied over the period."""
    n = w.shape[0] - 3
    for j in range(6):
        w[n + 1, j] = x1[j]
        w[n + 2, j] = u[j]
    r = np.empty((n + 2, 6))
    for i in range(n + 2):
        for j in range(6):
            acc = 0.0
            for k in range(n + 3):
                acc += H[i, k] * w[k, j]
            r[i, j] = acc
    for j in range(6):
        for i in range(n):
            w[i, j] = r[i, j]
        w[n, j] = w[n + 1, j]
        x2_hat[j] = r[n, j]
        x3_hat[j] = r[n + 1, j]


@kernel
def filtered_difference_step(tau_v: float, dt: float, x_prev: np.ndarray, v: np.ndarray,
                             x1: np.ndarray) -> None:
    """Velocity v (6,) of the sampled pose x1 (6,); x_prev becomes x1."""
    for j in range(6):
        v[j] = (x1[j] - x_prev[j] + tau_v * v[j]) / (tau_v + dt)
        x_prev[j] = x1[j]
