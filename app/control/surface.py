"""The nonsingular fast terminal sliding surface (eq. 25) and the equivalent acceleration.

Element-wise over the six axes, e = X_d - X, e_dot = Xd_dot - X_dot, and
x^a = sgn(x)|x|^a:

    s    = e + lambda1 e^(l/h) + lambda2 e_dot^(p/q)                            (25)
    a_eq = Xd_ddot + (1/lambda2)(q/p) e_dot^(2-p/q)
                   + (lambda1/lambda2)(l/h)(q/p) |e|^(l/h-1) e_dot^(2-p/q)      (29, 39, 41, 42)

With the control law's acceleration command a_eq - x3_hat + reaching term, the
e_dot terms of ds/dt cancel and ds/dt = -lambda2 (p/q)|e_dot|^(p/q-1) (reaching
term + x3_hat - x3): 2 - p/q > 0 and l/h - 1 > 0, so nothing is singular.

`surface` and `equivalent_acceleration` are the vectorized reference forms;
`surface_terms` is the plain-float form the 1 kHz loop uses (tested equal).
"""

from __future__ import annotations

import math

import numpy as np

from app.control.gains import Gains
from app.control.reaching_laws import signed_power


def surface(e, e_dot, g: Gains) -> np.ndarray:
    """s (eq. 25), element-wise; e [m or rad], e_dot [per s]."""
    e = np.asarray(e, dtype=float)
    return e + g.lambda1 * signed_power(e, g.lh) + g.lambda2 * signed_power(e_dot, g.pq)


def equivalent_acceleration(e, e_dot, xd_ddot, g: Gains) -> np.ndarray:
    """a_eq, the part of the acceleration command shared by every controller."""
    e = np.asarray(e, dtype=float)
    ed = signed_power(e_dot, 2.0 - g.pq)
    return (np.asarray(xd_ddot, dtype=float) + ed / (g.lambda2 * g.pq)
            * (1.0 + g.lambda1 * g.lh * np.abs(e) ** (g.lh - 1.0)))


class SurfaceConstants:
    """Exponents and coefficients of (25) and a_eq, precomputed as plain floats."""

    __slots__ = ("lam1", "lam2", "lh", "pq", "lh1", "pq2", "c_eq", "c_e", "c_eq_e")

    def __init__(self, g: Gains) -> None:
        self.lam1, self.lam2 = float(g.lambda1), float(g.lambda2)
        self.lh, self.pq = g.lh, g.pq
        self.lh1 = g.lh - 1.0        # power of |e| in a_eq
        self.pq2 = 2.0 - g.pq        # power of e_dot in a_eq
        self.c_eq = 1.0 / (g.lambda2 * g.pq)
        self.c_e = g.lambda1 * g.lh
        # a_eq = xdd + e_dot^(2-p/q) (c_eq + c_eq_e |e|^(l/h-1))
        self.c_eq_e = self.c_eq * self.c_e


def surface_terms(k: SurfaceConstants, e: float, ed: float, xdd: float) -> tuple[float, float]:
    """(s, a_eq) of one axis in plain floats."""
    ae, aed = abs(e), abs(ed)
    s = e + k.lam1 * math.copysign(ae ** k.lh, e) + k.lam2 * math.copysign(aed ** k.pq, ed)
    a_eq = xdd + k.c_eq * math.copysign(aed ** k.pq2, ed) * (1.0 + k.c_e * ae ** k.lh1)
    return s, a_eq
