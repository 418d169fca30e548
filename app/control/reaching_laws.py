"""Reaching laws of the thesis (eq. 13-15): ds/dt as a function of the sliding variable s.

These are the vectorized reference forms (`qprl`, `dprl`, `nrl`, `nrl_k3`,
`nrl_g`) for analysis, plots (Figure 5) and tests; they take s as a scalar or an
array of any shape. The control loop's compiled form, the reaching term the
controllers add to their acceleration command (minus the rate), is
`app.core.sliding_mode.reaching_term`; tests check both agree.

Powers of signed quantities follow the thesis: x^a means sgn(x)|x|^a
(`signed_power`).
"""

from __future__ import annotations

import math

import numpy as np


def signed_power(x, a: float):
    """sgn(x) |x|^a, element-wise (real for any real a > 0)."""
    return np.copysign(np.abs(x) ** a, x)


# -- vectorized laws: ds/dt -------------------------------------------------------
def qprl(s, k1: float, k2: float, m1: float):
    """Quick power reaching law (13): ds/dt = -k1 |s|^m1 sgn(s) - k2 s, 0 < m1 < 1."""
    s = np.asarray(s, dtype=float)
    return -k1 * signed_power(s, m1) - k2 * s


def dprl(s, k1: float, k2: float, w1: float, w2: float):
    """Double power reaching law (14): ds/dt = -k1 |s|^w1 sgn(s) - k2 |s|^w2 sgn(s)."""
    s = np.asarray(s, dtype=float)
    return -k1 * signed_power(s, w1) - k2 * signed_power(s, w2)


def nrl_k3(s, k1: float, epsilon: float, c: float):
    """NRL gain k3(s) = 2 k1 / (eps + (1 - eps) exp(-c (|s| - 1))); k3 = 2 k1 at |s| = 1."""
    return 2.0 * k1 / (epsilon + (1.0 - epsilon) * np.exp(-c * (np.abs(s) - 1.0)))


def nrl_g(s, r: float):
    """NRL power g(s): r where |s| >= 1, 1 where |s| < 1."""
    return np.where(np.abs(s) >= 1.0, r, 1.0)


def nrl(s, k1: float, k2: float, epsilon: float, c: float, eta: float, r: float):
    """New reaching law (15): ds/dt = -k3(s) tanh(s/eta) - k2 |s|^g(s) sgn(s)."""
    s = np.asarray(s, dtype=float)
    return (-nrl_k3(s, k1, epsilon, c) * np.tanh(s / eta)
            - k2 * signed_power(s, nrl_g(s, r)))


def nrl_finite_time_bound(s0: float, k2: float, r: float, sigma: float) -> float:
    """Upper bound (24) on the time the NRL takes from |s(0)| >= 1 to |s| = sigma [s]."""
    return (1.0 - abs(s0) ** (1.0 - r)) / ((r - 1.0) * k2) - math.log(sigma) / k2


# -- integration of ds/dt = law(s) ---------------------------------------------------
def integrate(rate, s0, duration: float, dt: float = 1e-3) -> tuple[np.ndarray, np.ndarray]:
    """Integrate ds/dt = rate(s) from s0 (scalar or array) by classic RK4 at a fixed step.

    rate: vectorized law, e.g. `lambda s: nrl(s, ...)`. duration, dt [s].
    Returns (t (n,), s (n, *shape of s0)). RK4's stability on the NRL's
    linear part near 0 (slope k3/eta + k2) needs dt * slope < 2.7.
    """
    n = int(round(duration / dt))
    s = np.array(s0, dtype=float)
    out = np.empty((n + 1, *s.shape))
    out[0] = s
    for i in range(n):
        a = rate(s)
        b = rate(s + 0.5 * dt * a)
        c = rate(s + 0.5 * dt * b)
        d = rate(s + dt * c)
        s = s + dt / 6.0 * (a + 2.0 * b + 2.0 * c + d)
        out[i + 1] = s
    return np.arange(n + 1) * dt, out


def first_time_below(t: np.ndarray, s: np.ndarray, threshold: float) -> float | None:
    """First time |s| < threshold, interpolated linearly between samples [s]; None if never."""
    a = np.abs(np.asarray(s))
    below = np.flatnonzero(a < threshold)
    if below.size == 0:
        return None
    i = int(below[0])
    if i == 0:
        return float(t[0])
    frac = (a[i - 1] - threshold) / (a[i - 1] - a[i])
    return float(t[i - 1] + frac * (t[i] - t[i - 1]))
