"""Reaching laws of the thesis (eq. 13-15): ds/dt as a function of the sliding variable s.

Each law is given twice:

- vectorized numpy functions (`qprl`, `dprl`, `nrl`, `nrl_k3`, `nrl_g`) for
  analysis, plots and tests; they take s as a scalar or an array of any shape;
- plain-float versions (`*_term`) returning the *reaching term* the controllers
  add to their acceleration command, i.e. minus the rate: at a 1 kHz loop on
  six axes, `math` on floats costs a fraction of numpy's per-call overhead.
  Tests check both agree.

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


# -- plain-float reaching terms (= -ds/dt) for the control loop ---------------------
def qprl_term(s: float, k1: float, k2: float, m1: float) -> float:
    """k1 |s|^m1 sgn(s) + k2 s, the reaching part of (41)."""
    return k1 * math.copysign(abs(s) ** m1, s) + k2 * s


def dprl_term(s: float, k1: float, k2: float, w1: float, w2: float) -> float:
    """k1 |s|^w1 sgn(s) + k2 |s|^w2 sgn(s), the reaching part of (42)."""
    a = abs(s)
    return math.copysign(k1 * a ** w1 + k2 * a ** w2, s)


def nrl_term(s: float, k1: float, k2: float, epsilon: float, c: float, eta: float,
             r: float) -> float:
    """k3(s) tanh(s/eta) + k2 |s|^g sgn(s), the reaching part of (28-30) and (39)."""
    a = abs(s)
    k3 = 2.0 * k1 / (epsilon + (1.0 - epsilon) * math.exp(-c * (a - 1.0)))
    return k3 * math.tanh(s / eta) + k2 * math.copysign(a ** (r if a >= 1.0 else 1.0), s)


# Batch forms over a list of s (one call per control period: Python call overhead
# is a sizeable part of a 1 kHz step on six axes).
def qprl_terms(s: list[float], k1: float, k2: float, m1: float) -> list[float]:
    """`qprl_term` of each element of s."""
    copysign = math.copysign
    return [k1 * copysign(abs(x) ** m1, x) + k2 * x for x in s]


def dprl_terms(s: list[float], k1: float, k2: float, w1: float, w2: float) -> list[float]:
    """`dprl_term` of each element of s."""
    copysign = math.copysign
    return [copysign(k1 * abs(x) ** w1 + k2 * abs(x) ** w2, x) for x in s]


def nrl_terms(s: list[float], k1: float, k2: float, epsilon: float, c: float, eta: float,
              r: float) -> list[float]:
    """`nrl_term` of each element of s."""
    exp, tanh, copysign = math.exp, math.tanh, math.copysign
    k1x2, one_eps, inv_eta = 2.0 * k1, 1.0 - epsilon, 1.0 / eta
    out = []
    for x in s:
        a = abs(x)
        k3 = k1x2 / (epsilon + one_eps * exp(c - c * a))
        out.append(k3 * tanh(x * inv_eta) + k2 * (copysign(a ** r, x) if a >= 1.0 else x))
    return out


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
