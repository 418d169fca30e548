"""Kernel of the actuator faults (thesis eq. 6-7).

While leg i's fault is active (start <= t < end):

    tau_i^f = (1 - rho_i(t)) tau_i + f_i(t),   rho_i clipped to [0, 1],

each of rho_i, f_i a constant plus a sum of amplitude * sin|cos(omega t + phase).
`app.control.faults.FaultSet` packs them once:
legs (n, 5) = [leg index 0..5, start, end (inf: never), rho constant, bias constant];
terms (m, 6) = [row in legs, channel (RHO | BIAS), kind (SIN | COS), amplitude,
omega, phase], in the order the signal sums them.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.jit import kernel

RHO, BIAS = 0, 1
SIN, COS = 0, 1


@kernel
def state(legs: np.ndarray, terms: np.ndarray, t: float, rho: np.ndarray, bias: np.ndarray,
          faulty: np.ndarray) -> bool:
    """rho (6,), bias (6,) [N] and faulty (6,) (1.0 per faulty leg) at time t; any faulty?"""
    rho[:] = 0.0
    bias[:] = 0.0
    faulty[:] = 0.0
    found = False
    for row in range(legs.shape[0]):
        if not (t >= legs[row, 1] and t < legs[row, 2]):
            continue
        r, f = legs[row, 3], legs[row, 4]
        for k in range(terms.shape[0]):
            if terms[k, 0] != row:
                continue
            x = terms[k, 4] * t + terms[k, 5]
            term = terms[k, 3] * (math.sin(x) if terms[k, 2] == SIN else math.cos(x))
            if terms[k, 1] == RHO:
                r += term
            else:
                f += term
        i = int(legs[row, 0])
        rho[i] = min(max(r, 0.0), 1.0)
        bias[i] = f
        faulty[i] = 1.0
        found = True
    return found


@kernel
def apply(rho: np.ndarray, bias: np.ndarray, faulty: np.ndarray, tau: np.ndarray,
          out: np.ndarray) -> None:
    """The leg forces (6,) [N] the faulty actuators deliver for the command tau (6,)."""
    for i in range(6):
        out[i] = (1.0 - rho[i]) * tau[i] + bias[i] if faulty[i] != 0.0 else tau[i]
