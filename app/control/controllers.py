"""The thesis's controllers behind one interface (eq. 28-30, 39, 41, 42).

Every controller computes, element-wise over the six axes of X (Euler coordinates),

    F = M_o (a_eq - x3_hat + reaching term(s)) + V_o + G_o,     tau = J^-T F,

with s and a_eq from `app.control.surface` and:

| name               | display name      | x2 (velocity)          | x3_hat | reaching term |
|--------------------|-------------------|------------------------|--------|---------------|
| nftsmc             | NFTSMC            | filtered difference    | 0      | NRL (39)      |
| ftc-nftsmc1        | FTC-NFTSMC1       | ESO1 (11)              | ESO1   | NRL           |
| proposed           | Proposed FTC      | ESO2 (12)              | ESO2   | NRL (28-30)   |
| ftc-nftsmc2-qprl   | FTC-NFTSMC2-QPRL  | ESO2                   | ESO2   | QPRL (41)     |
| ftc-nftsmc2-dprl   | FTC-NFTSMC2-DPRL  | ESO2                   | ESO2   | DPRL (42)     |

The controller sees what the real device gives: the pose from forward
kinematics of the measured leg lengths. NFTSMC's velocity is the filtered
difference v_k = (X_k - X_{k-1} + tau_v v_{k-1}) / (tau_v + dt) (backward Euler
of tau_v dv/dt + v = dX/dt, tau_v = `Gains.velocity_filter_s`: `velocity_tau`, by
default mu/alpha1 of ESO2, so NFTSMC gets the velocity quality ESO2 gives and
follows a mu override).

Outside baselines (`computed-torque`, `super-twisting`) live in
`app.control.baselines`; `make_controller` finds them there.

The observers' input u = M_o^-1 (F - V_o - G_o) is the acceleration command
itself while no leg saturates; when the leg-force limit clips tau, u is
recomputed from the clipped forces so the observer does not wind up.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.control.gains import Gains
from app.control.observers import ESO1, ESO2
from app.control.reaching_laws import dprl_terms, nrl_terms, qprl_terms
from app.control.surface import SurfaceConstants
from app.errors import HapticTeleopError, InputError

try:  # np.linalg.solve costs ~10 us here, mostly argument checking; its gufunc ~3 us
    from numpy.linalg._umath_linalg import solve1 as _solve1
except ImportError:  # pragma: no cover - other numpy layouts
    _solve1 = np.linalg.solve


class ControlError(HapticTeleopError):
    """The controller cannot compute a command (singular Jacobian or mass matrix)."""


@dataclass(frozen=True, slots=True)
class ControlOutput:
    """One control period's result.

    F: generalized force (6,) on X [N, N, N, and N m per rad of each Euler angle];
    tau: leg forces (6,) [N] (+ extends), clipped to the leg-force limit;
    s: sliding variables (6,); x2_hat: velocity estimate (6,) [m/s, rad/s];
    x3_hat: lumped-disturbance estimate (6,) [m/s^2, rad/s^2] (zeros for NFTSMC);
    saturated: per leg 1..6 (index 0..5), whether tau was clipped.
    """

    F: np.ndarray
    tau: np.ndarray
    s: np.ndarray
    x2_hat: np.ndarray
    x3_hat: np.ndarray
    saturated: tuple[bool, ...]

    @property
    def any_saturated(self) -> bool:
        return any(self.saturated)


DISPLAY_NAMES = {
    "nftsmc": "NFTSMC",
    "ftc-nftsmc1": "FTC-NFTSMC1",
    "proposed": "Proposed FTC",
    "ftc-nftsmc2-qprl": "FTC-NFTSMC2-QPRL",
    "ftc-nftsmc2-dprl": "FTC-NFTSMC2-DPRL",
    "computed-torque": "Computed torque",
    "super-twisting": "Super-twisting",
}


class _FilteredDifference:
    """Velocity of a sampled pose by a first-order filtered backward difference."""

    def __init__(self, tau: float) -> None:
        self.tau = float(tau)

    def reset(self, x1) -> None:
        self._x = np.array(x1, dtype=float)
        self._v = np.zeros(6)

    def step(self, dt: float, x1, u) -> tuple[np.ndarray, np.ndarray]:
        v = (x1 - self._x + self.tau * self._v) / (self.tau + dt)
        self._x = np.array(x1, dtype=float)
        self._v = v
        return v, _ZEROS


_ZEROS = np.zeros(6)
_ZEROS.setflags(write=False)


class SlidingModeController:
    """NFTSM controller with an optional observer and a chosen reaching law.

    gains: `Gains`; dynamics: nominal model with `terms(pose, vel) -> (M_o, V_o, G_o)`;
    period: control period [s] (checked against the observer's step-size limit);
    observer: "eso1", "eso2" or "difference"; law: "nrl", "qprl" or "dprl";
    leg_force_limit: |tau| bound [N] applied to the command (None: unlimited).
    """

    def __init__(self, name: str, gains: Gains, dynamics, period: float, observer: str,
                 law: str, leg_force_limit: float | None = None) -> None:
        self.name = name
        self.display_name = DISPLAY_NAMES.get(name, name)
        self.gains = gains
        self.dynamics = dynamics
        self.period = float(period)
        g = gains
        if observer == "eso1":
            self.observer = ESO1(g.eso1_alpha1, g.eso1_alpha2, g.eso1_alpha3, g.mu)
        elif observer == "eso2":
            self.observer = ESO2(g.eso2_alpha1, g.eso2_alpha2, g.mu)
        elif observer == "difference":
            self.observer = _FilteredDifference(g.velocity_filter_s)
        else:
            raise ValueError(f"unknown observer {observer!r}; expected eso1, eso2 or difference")
        if hasattr(self.observer, "_discretize"):
            self.observer._discretize(self.period)  # noqa: SLF001 - fail early on a bad period
        laws = {"nrl": (nrl_terms, (g.k1, g.k2, g.epsilon, g.c, g.eta, g.r)),
                "qprl": (qprl_terms, (g.k1, g.k2, g.w1)),
                "dprl": (dprl_terms, (g.k1, g.k2, g.w1, g.w2))}
        if law not in laws:
            raise ValueError(f"unknown reaching law {law!r}; expected one of {', '.join(laws)}")
        self.observer_kind, self.law = observer, law
        self._law, self._law_args = laws[law]
        self._k = SurfaceConstants(g)
        self.leg_force_limit = None if leg_force_limit is None else float(leg_force_limit)
        self._u = np.zeros(6)

    @property
    def acceleration_command(self) -> np.ndarray:
        """u = M_o^-1 (F - V_o - G_o) of the last step (6,): the observer's next input."""
        return self._u

    def reset(self, pose) -> None:
        """Start from rest at the measured `pose` (6,): estimates zero, no force applied yet."""
        self.observer.reset(np.asarray(pose, dtype=float))
        self._u = np.zeros(6)

    def step(self, dt: float, pose_measured, X_d, Xd_dot, Xd_ddot, J) -> ControlOutput:
        """One control period.

        dt: control period [s]; pose_measured: X (6,) from FK of the leg lengths;
        X_d, Xd_dot, Xd_ddot: reference pose, rate, acceleration (6,);
        J: Jacobian (6, 6) at the measured pose (d lengths/dt = J dX/dt).
        """
        x2h, x3h = self.observer.step(dt, pose_measured, self._u)
        M, V, G = self.dynamics.terms(pose_measured, x2h)
        k = self._k
        lam1, lam2, lh, pq, lh1, pq2, c_eq, c_eq_e = (k.lam1, k.lam2, k.lh, k.pq, k.lh1, k.pq2,
                                                   k.c_eq, k.c_eq_e)
        s_list, base = [], []
        # Plain floats: six axes of scalar math cost less than numpy's per-call overhead.
        for xd, x, vd, v, ad, d in zip(X_d.tolist(), pose_measured.tolist(), Xd_dot.tolist(),
                                       x2h.tolist(), Xd_ddot.tolist(), x3h.tolist()):
            e, ed = xd - x, vd - v
            ae, aed = abs(e), abs(ed)
            pe, pd, q = ae ** lh, aed ** pq, aed ** pq2
            if e < 0.0:
                pe = -pe
            if ed < 0.0:
                pd, q = -pd, -q
            s_list.append(e + lam1 * pe + lam2 * pd)
            base.append(ad + q * (c_eq + c_eq_e * ae ** lh1) - d)  # a_eq - x3_hat
        reach = self._law(s_list, *self._law_args)
        v = np.array([b + r for b, r in zip(base, reach)])
        F = M @ v + V + G
        tau = _solve1(J.T, F)
        saturated = _NO_SATURATION
        tau_list = tau.tolist()
        peak = max(map(abs, tau_list))
        if not peak < 1e300:  # NaN or inf: the check np.linalg.solve would have made
            raise ControlError("leg forces are not finite: the Jacobian is singular at pose "
                               f"{np.array2string(np.asarray(pose_measured), precision=4)}")
        limit = self.leg_force_limit
        if limit is not None and peak > limit:
            saturated = tuple(abs(t) > limit for t in tau_list)
            tau = np.clip(tau, -limit, limit)
            F = J.T @ tau
            v = np.linalg.solve(M, F - V - G)
        self._u = v
        return ControlOutput(F, tau, np.array(s_list), x2h, x3h, saturated)


_NO_SATURATION = (False,) * 6


def _factory(observer: str, law: str):
    def make(name: str, gains: Gains, dynamics, period: float,
             leg_force_limit: float | None = None) -> SlidingModeController:
        return SlidingModeController(name, gains, dynamics, period, observer, law,
                                     leg_force_limit)
    return make


CONTROLLERS = {
    "nftsmc": _factory("difference", "nrl"),
    "ftc-nftsmc1": _factory("eso1", "nrl"),
    "proposed": _factory("eso2", "nrl"),
    "ftc-nftsmc2-qprl": _factory("eso2", "qprl"),
    "ftc-nftsmc2-dprl": _factory("eso2", "dprl"),
}


def make_controller(name: str, gains: Gains, dynamics, period: float,
                    leg_force_limit: float | None = None) -> SlidingModeController:
    """The registry's controller `name` (see the module table).

    period: control period [s]; leg_force_limit: actuator bound [N] or None.
    """
    factory = CONTROLLERS.get(name)
    if factory is None:
        from app.control.baselines import BASELINES  # lazy: baselines import this module

        factory = BASELINES.get(name)
    if factory is None:
        raise InputError(f"unknown controller {name!r}; known: "
                         f"{', '.join(DISPLAY_NAMES)}")
    return factory(name, gains, dynamics, period, leg_force_limit)
