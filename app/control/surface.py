"""The nonsingular fast terminal sliding surface (eq. 25) and the equivalent acceleration.

Element-wise over the six axes, e = X_d - X, e_dot = Xd_dot - X_dot, and
x^a = sgn(x)|x|^a:

    s    = e + lambda1 e^(l/h) + lambda2 e_dot^(p/q)                            (25)
    a_eq = Xd_ddot + (1/lambda2)(q/p) e_dot^(2-p/q)
                   + (lambda1/lambda2)(l/h)(q/p) |e|^(l/h-1) e_dot^(2-p/q)      (29, 39, 41, 42)

With the control law's acceleration command a_eq - x3_hat + reaching term, the
e_dot terms of ds/dt cancel and ds/dt = -lambda2 (p/q)|e_dot|^(p/q-1) (reaching
term + x3_hat - x3): 2 - p/q > 0 and l/h - 1 > 0, so nothing is singular.

`surface` and `equivalent_acceleration` are the vectorized reference forms; the
1 kHz loop's compiled form is `app.core.sliding_mode.step` (tested equal).
"""

from __future__ import annotations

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
