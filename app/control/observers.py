"""Extended state observers ESO1 (eq. 11) and ESO2 (eq. 12), six axes each.

Model (eq. 10), per generalized axis: x1 = X, x2 = dX/dt, and the extended
state x3, the lumped disturbance in acceleration [m/s^2 or rad/s^2]:

    dx2/dt = u + x3,   u = M_o^-1 (F - V_o - G_o)  (nominal acceleration of the applied force).

ESO1 (conventional linear ESO), eps = x1 - x1_hat:
    dx1_hat = x2_hat + a1/mu eps,  dx2_hat = u + a2/mu^2 eps + x3_hat,  dx3_hat = a3/mu^3 eps.
ESO2 (Ran, Li & Xie 2021), a cascade of two first-order filters:
    dphi1 = a1/mu (x1 - phi1),  x2_hat = a1/mu (x1 - phi1),
    dphi2 = u + a2/mu (x2_hat - phi2),  x3_hat = a2/mu (x2_hat - phi2).

Discretization (ours; the thesis gives none). Both observers are linear, so each
control period is integrated *exactly* with the matrix exponential, under the
input model the loop actually has: u is held constant over the period (it is
the force applied since the last tick: zero-order hold) and x1 moves linearly
between the previous and the newest measurement (first-order hold). The update
is then one (rows x 5) @ (5 x 6) product per tick for all six axes. Unlike
forward Euler (stable only for dt < 2 mu / alpha), an exact discretization of
a stable observer is stable for any dt, and it tracks a ramp x1 = v t with
x2_hat = v exactly (a zero-order hold of x1 would read 10 % low at mu/a1 = 5 dt).

Step-size limit: the observer can only resolve what the samples carry, so we
require dt * |fastest observer pole| <= 1 (ESO1 with alpha = (3, 3, 1): triple
pole at -1/mu, so dt <= mu; ESO2: poles -a1/mu, -a2/mu, so dt <= mu / max(a)).
The thesis's mu = 0.005 at 1 kHz gives 0.2; a larger dt raises ObserverError.

Lag: on a slowly varying disturbance x3_hat trails x3 by about 3 mu (ESO1,
alpha = (3, 3, 1)) and 2 mu (ESO2, alpha = (1, 1): two first-order filters of
time constant mu each), not mu. ESO1's gains must be Hurwitz (alpha1 alpha2 >
alpha3); `eso1_hurwitz_problem` says why not.

NFTSMC and the outside baselines have no ESO. The baselines get the velocity from
`FilteredDifference`; NFTSMC runs the same filtered difference inside the compiled
`app.core.sliding_mode` kernel. ESO1, ESO2 and `FilteredDifference` are `Observer`s.
"""

from __future__ import annotations

from typing import Protocol

import numpy as np

from app.core import observers as core_observers
from app.errors import HapticTeleopError


class ObserverError(HapticTeleopError, ValueError):
    """Observer parameters or step size it cannot be used with."""


class Observer(Protocol):
    """Estimates of the six axes' velocity and lumped disturbance from the sampled pose."""

    def reset(self, x1: np.ndarray) -> None:
        """Start at rest at the measured pose x1 (6,): the estimates are zero."""

    def step(self, dt: float, x1: np.ndarray,
             u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one period dt [s] to the measurement x1 (6,), with the acceleration
        command u (6,) applied over it; (x2_hat (6,) [m/s, rad/s], x3_hat (6,)
        [m/s^2, rad/s^2]) at the new tick."""


class FilteredDifference:
    """Velocity of a sampled pose by a first-order filtered backward difference with time
    constant `tau` [s] (`app.core.observers.filtered_difference_step`); no disturbance
    estimate (x3_hat = 0). State [x_prev (6), v (6)]."""

    def __init__(self, tau: float) -> None:
        self.tau = float(tau)
        self.state = np.zeros(12)

    def reset(self, x1: np.ndarray) -> None:
        self.state[:6] = x1
        self.state[6:] = 0.0

    def step(self, dt: float, x1: np.ndarray,
             u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        core_observers.filtered_difference_step(self.tau, dt, self.state[:6], self.state[6:],
                                                np.asarray(x1, dtype=float))
        return self.state[6:].copy(), _ZEROS


_ZEROS = np.zeros(6)
_ZEROS.setflags(write=False)


def expm(a: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (small matrices)."""
    norm = float(np.abs(a).sum(axis=1).max())
    squarings = max(0, int(np.ceil(np.log2(norm / 0.25))) if norm > 0.25 else 0)
    x = a / 2.0 ** squarings
    out = np.eye(a.shape[0])
    term = np.eye(a.shape[0])
    for k in range(1, 20):
        term = term @ x / k
        out = out + term
    for _ in range(squarings):
        out = out @ out
    return out


class _LinearObserver:
    """dz/dt = A z + bx x1 + bu u per axis; outputs = C z + d x1 (six axes as columns)."""

    n_axes = 6

    def __init__(self, A: list[list[float]], bx: list[float], bu: list[float],
                 C: list[list[float]], d: list[float]) -> None:
        self._A = np.asarray(A, dtype=float)
        self._bx = np.asarray(bx, dtype=float)
        self._bu = np.asarray(bu, dtype=float)
        self._C = np.asarray(C, dtype=float)
        self._d = np.asarray(d, dtype=float)
        self.fastest_pole = float(np.abs(np.linalg.eigvals(self._A)).max())  # [rad/s]
        n = self._A.shape[0]
        self._n = n
        # columns: z (n), x1 at the previous tick, x1 now, u over the period
        self._w = np.zeros((n + 3, self.n_axes))
        self._dt: float | None = None
        self._h = np.zeros((n + 2, n + 3))   # the step matrix, once discretized
        self._last = np.zeros((2, self.n_axes))

    def discretize(self, dt: float) -> None:
        """The exact one-period step matrix for period dt [s]; ObserverError when dt is too
        long for the fastest pole."""
        if not dt > 0:
            raise ObserverError(f"observer step dt must be > 0 s, got {dt!r}")
        if dt * self.fastest_pole > 1.0:
            raise ObserverError(
                f"observer step dt = {dt:g} s is too long for its fastest pole "
                f"{self.fastest_pole:.4g} rad/s (needs dt * pole <= 1): raise mu, lower the "
                "alphas or shorten the control period")
        n = self._n
        # augmented state [z, x1, u, w]: x1' = w (the slope between samples), u' = w' = 0
        m = np.zeros((n + 3, n + 3))
        m[:n, :n] = self._A
        m[:n, n] = self._bx
        m[:n, n + 1] = self._bu
        m[n, n + 2] = 1.0
        e = expm(m * dt)
        phi, g_x, g_u, g_w = e[:n, :n], e[:n, n], e[:n, n + 1], e[:n, n + 2] / dt
        step = np.zeros((n, n + 3))
        step[:, :n] = phi
        step[:, n] = g_x - g_w          # x1 at the previous tick
        step[:, n + 1] = g_w            # x1 now
        step[:, n + 2] = g_u
        # outputs at the new tick: C z_new + d x1_now
        out = self._C @ step
        out[:, n + 1] += self._d
        self._h = np.vstack([step, out])
        self._dt = dt

    def _set(self, z: np.ndarray, x1: np.ndarray) -> None:
        self._w[:self._n] = z
        self._w[self._n] = x1
        self._w[self._n + 2] = 0.0
        self._last = self._C @ z + self._d[:, None] * np.asarray(x1, dtype=float)

    def matrices(self, dt: float) -> tuple[np.ndarray, np.ndarray]:
        """(H, w) for `app.core.observers.linear_observer_step` at period dt [s]."""
        if dt != self._dt:
            self.discretize(dt)
        return self._h, self._w

    def step(self, dt: float, x1: np.ndarray,
             u: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance one period to the measurement x1 (6,), u (6,) applied over the period.

        dt: period [s]. Returns (x2_hat (6,), x3_hat (6,)) at the new tick.
        """
        H, w = self.matrices(dt)
        last = np.empty((2, 6))
        core_observers.linear_observer_step(H, w, np.array(x1, dtype=float),
                                            np.array(u, dtype=float), last[0], last[1])
        self._last = last
        return last[0], last[1]

    @property
    def x2_hat(self) -> np.ndarray:
        """Velocity estimate (6,) at the last tick."""
        return self._last[0].copy()

    @property
    def x3_hat(self) -> np.ndarray:
        """Lumped-disturbance estimate (6,) at the last tick [acceleration units]."""
        return self._last[1].copy()


def eso1_hurwitz_problem(alpha1: float, alpha2: float, alpha3: float) -> str | None:
    """Why ESO1's estimation error with these (positive) gains diverges, or None.

    The error obeys p^3 + alpha1 p^2 + alpha2 p + alpha3 = 0 in p = mu s; by Routh-
    Hurwitz its roots are all in the left half plane iff alpha1 alpha2 > alpha3.
    """
    if alpha1 * alpha2 > alpha3:
        return None
    return (f"gains alpha1 = {alpha1:g}, alpha2 = {alpha2:g}, alpha3 = {alpha3:g} are not "
            f"Hurwitz (error poles in the right half plane): p^3 + alpha1 p^2 + alpha2 p + "
            f"alpha3 needs alpha1 * alpha2 > alpha3, got {alpha1 * alpha2:g} <= {alpha3:g}")


class ESO1(_LinearObserver):
    """Conventional linear ESO (eq. 11); state [x1_hat, x2_hat, x3_hat] per axis."""

    def __init__(self, alpha1: float, alpha2: float, alpha3: float, mu: float) -> None:
        for name, v in (("alpha1", alpha1), ("alpha2", alpha2), ("alpha3", alpha3), ("mu", mu)):
            if not v > 0:
                raise ObserverError(f"ESO1 {name} must be > 0, got {v!r}")
        reason = eso1_hurwitz_problem(alpha1, alpha2, alpha3)
        if reason:
            raise ObserverError(f"ESO1 {reason}")
        a1, a2, a3 = alpha1 / mu, alpha2 / mu**2, alpha3 / mu**3
        super().__init__(A=[[-a1, 1, 0], [-a2, 0, 1], [-a3, 0, 0]], bx=[a1, a2, a3],
                         bu=[0, 1, 0], C=[[0, 1, 0], [0, 0, 1]], d=[0, 0])

    def reset(self, x1: np.ndarray, x2: np.ndarray | None = None,
              x3: np.ndarray | None = None) -> None:
        """Start at the measured x1 (6,); velocity and disturbance estimates default to 0."""
        x1 = np.asarray(x1, dtype=float)
        z = np.zeros((3, 6))
        z[0] = x1
        z[1] = 0.0 if x2 is None else x2
        z[2] = 0.0 if x3 is None else x3
        self._set(z, x1)


class ESO2(_LinearObserver):
    """ESO of Ran, Li & Xie (eq. 12); state [phi1, phi2] per axis."""

    def __init__(self, alpha1: float, alpha2: float, mu: float) -> None:
        for name, v in (("alpha1", alpha1), ("alpha2", alpha2), ("mu", mu)):
            if not v > 0:
                raise ObserverError(f"ESO2 {name} must be > 0, got {v!r}")
        a1, a2 = alpha1 / mu, alpha2 / mu
        self._a1, self._a2 = a1, a2
        # x2_hat = a1 (x1 - phi1); x3_hat = a2 (x2_hat - phi2)
        super().__init__(A=[[-a1, 0], [-a2 * a1, -a2]], bx=[a1, a2 * a1], bu=[0, 1],
                         C=[[-a1, 0], [-a2 * a1, -a2]], d=[a1, a2 * a1])

    def reset(self, x1: np.ndarray, x2: np.ndarray | None = None,
              x3: np.ndarray | None = None) -> None:
        """Start at the measured x1 (6,); velocity and disturbance estimates default to 0."""
        x1 = np.asarray(x1, dtype=float)
        x2 = np.zeros(6) if x2 is None else np.asarray(x2, dtype=float)
        x3 = np.zeros(6) if x3 is None else np.asarray(x3, dtype=float)
        z = np.vstack([x1 - x2 / self._a1, x2 - x3 / self._a2])
        self._set(z, x1)
