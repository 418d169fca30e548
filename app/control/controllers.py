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

from collections.abc import Callable
from dataclasses import dataclass
from typing import Protocol, TypeAlias

import numpy as np

from app.control.gains import Gains
from app.control.observers import ESO1, ESO2
from app.core import sliding_mode as sm
from app.core.arrays import f64
from app.errors import HapticTeleopError, InputError
from app.model.dynamics import NominalModel


def _fast_solve() -> Callable[[np.ndarray, np.ndarray], np.ndarray]:
    """np.linalg.solve costs ~10 us here, mostly argument checking; its gufunc ~3 us."""
    try:
        from numpy.linalg._umath_linalg import solve1
    except ImportError:  # pragma: no cover - other numpy layouts
        return np.linalg.solve
    return solve1


_solve1 = _fast_solve()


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


class Controller(Protocol):
    """The inner-loop controller interface every controller implements (the thesis's five,
    `app.control.baselines`): rest at a pose, then one step per control period."""

    name: str
    display_name: str

    def reset(self, pose: np.ndarray) -> None:
        """Start from rest at the measured pose (6,)."""

    def step(self, dt: float, pose_measured: np.ndarray, X_d: np.ndarray, Xd_dot: np.ndarray,
             Xd_ddot: np.ndarray, J: np.ndarray) -> ControlOutput:
        """Leg forces for one period (see `SlidingModeController.step`)."""

    @property
    def acceleration_command(self) -> np.ndarray:
        """u = M_o^-1 (F - V_o - G_o) of the last step (6,)."""


DISPLAY_NAMES = {
    "nftsmc": "NFTSMC",
    "ftc-nftsmc1": "FTC-NFTSMC1",
    "proposed": "Proposed FTC",
    "ftc-nftsmc2-qprl": "FTC-NFTSMC2-QPRL",
    "ftc-nftsmc2-dprl": "FTC-NFTSMC2-DPRL",
    "computed-torque": "Computed torque",
    "super-twisting": "Super-twisting",
}


# A controller of the registry: (name, gains, nominal model, period [s], leg-force
# limit [N] or None) -> the controller.
ControllerFactory: TypeAlias = Callable[[str, Gains, NominalModel, float, float | None],
                                        Controller]
# The packed arguments of `app.core.sliding_mode.step` before dt: kinds, prm, H, w, state,
# and the model's prm, Mc, Gc.
KernelArrays: TypeAlias = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray,
                                np.ndarray, np.ndarray, np.ndarray]

_OBSERVERS = {"eso1": sm.LINEAR, "eso2": sm.LINEAR, "difference": sm.DIFFERENCE}
_LAWS = {"nrl": sm.NRL, "qprl": sm.QPRL, "dprl": sm.DPRL}


class SlidingModeController:
    """NFTSM controller with an optional observer and a chosen reaching law.

    gains: `Gains`; dynamics: a `NominalModel`; period: control period [s]
    (checked against the observer's step-size limit); observer: "eso1", "eso2" or
    "difference"; law: "nrl", "qprl" or "dprl"; leg_force_limit: |tau| bound [N]
    applied to the command (None: unlimited). The equations are in
    `app.core.sliding_mode`; this class validates and packs their parameters.
    """

    def __init__(self, name: str, gains: Gains, dynamics: NominalModel, period: float,
                 observer: str, law: str, leg_force_limit: float | None = None) -> None:
        self.name = name
        self.display_name = DISPLAY_NAMES.get(name, name)
        self.gains = gains
        self.dynamics = dynamics
        self.period = float(period)
        g = gains
        if observer not in _OBSERVERS:
            raise ValueError(f"unknown observer {observer!r}; expected eso1, eso2 or difference")
        if law not in _LAWS:
            raise ValueError(f"unknown reaching law {law!r}; expected one of {', '.join(_LAWS)}")
        self.observer: ESO1 | ESO2 | None = None
        if observer == "eso1":
            self.observer = ESO1(g.eso1_alpha1, g.eso1_alpha2, g.eso1_alpha3, g.mu)
        elif observer == "eso2":
            self.observer = ESO2(g.eso2_alpha1, g.eso2_alpha2, g.mu)
        if self.observer is not None:
            self.observer.discretize(self.period)  # fail early on a bad period
        self.law = law
        self.leg_force_limit = None if leg_force_limit is None else float(leg_force_limit)
        model = dynamics.packed()
        self._model = model
        self.kinds = np.array([_OBSERVERS[observer], _LAWS[law], model.kind], dtype=np.int64)
        self.prm = _pack_gains(g, self.leg_force_limit)
        self.state = np.zeros(sm.N_CS)   # u, filter x, filter v (app.core.sliding_mode CS_*)
        self._no_observer = np.zeros((1, 1)), np.zeros((4, 6))
        self._arrays: KernelArrays | None = None

    @property
    def acceleration_command(self) -> np.ndarray:
        """u = M_o^-1 (F - V_o - G_o) of the last step (6,): the observer's next input."""
        return self.state[sm.CS_U:sm.CS_U + 6].copy()

    def reset(self, pose: np.ndarray) -> None:
        """Start from rest at the measured `pose` (6,): estimates zero, no force applied yet."""
        pose = np.asarray(pose, dtype=float)
        self.state[:] = 0.0
        self.state[sm.CS_X:sm.CS_X + 6] = pose
        if self.observer is not None:
            self.observer.reset(pose)

    def observer_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """The observer's step matrix H and state w for `app.core.sliding_mode.step`."""
        if self.observer is None:
            return self._no_observer
        return self.observer.matrices(self.period)

    def kernel_arrays(self, dt: float) -> KernelArrays:
        """The packed arguments of `app.core.sliding_mode.step` for period dt [s]:
        kinds, prm, H, w, state, and the model's prm, Mc, Gc."""
        if dt != self.period:
            self.period = float(dt)
            self._arrays = None
        if self._arrays is None:
            H, w = self.observer_arrays()
            m = self._model
            self._arrays = (self.kinds, self.prm, H, w, self.state, m.prm, m.Mc, m.Gc)
        return self._arrays

    def step(self, dt: float, pose_measured: np.ndarray, X_d: np.ndarray, Xd_dot: np.ndarray,
             Xd_ddot: np.ndarray, J: np.ndarray) -> ControlOutput:
        """One control period.

        dt: control period [s]; pose_measured: X (6,) from FK of the leg lengths;
        X_d, Xd_dot, Xd_ddot: reference pose, rate, acceleration (6,);
        J: Jacobian (6, 6) at the measured pose (d lengths/dt = J dX/dt).
        """
        out = np.empty(sm.N_OUT)
        pose = f64(pose_measured)
        if sm.step(*self.kernel_arrays(dt), dt, pose, f64(X_d), f64(Xd_dot), f64(Xd_ddot),
                   f64(J), out) != sm.OK:
            raise ControlError(not_finite_message(pose))
        return output_from(out)


def not_finite_message(pose: np.ndarray) -> str:
    return ("leg forces are not finite: the Jacobian is singular at pose "
            f"{np.array2string(np.asarray(pose), precision=4)}")


def output_from(out: np.ndarray) -> ControlOutput:
    """A `ControlOutput` on the kernel's output buffer (views, no copies)."""
    sat = out[sm.OUT_SAT:sm.OUT_SAT + 6]
    return ControlOutput(out[sm.OUT_F:sm.OUT_F + 6], out[sm.OUT_TAU:sm.OUT_TAU + 6],
                         out[sm.OUT_S:sm.OUT_S + 6], out[sm.OUT_X2:sm.OUT_X2 + 6],
                         out[sm.OUT_X3:sm.OUT_X3 + 6],
                         _NO_SATURATION if not sat.any() else tuple(bool(x) for x in sat))



def _pack_gains(g: Gains, leg_force_limit: float | None) -> np.ndarray:
    """The kernel's parameter vector (`app.core.sliding_mode` PRM_*)."""
    prm = np.zeros(sm.N_PRM)
    c_eq = 1.0 / (g.lambda2 * g.pq)
    prm[sm.PRM_LAM1], prm[sm.PRM_LAM2] = g.lambda1, g.lambda2
    prm[sm.PRM_LH], prm[sm.PRM_PQ] = g.lh, g.pq
    prm[sm.PRM_LH1], prm[sm.PRM_PQ2] = g.lh - 1.0, 2.0 - g.pq
    prm[sm.PRM_C_EQ], prm[sm.PRM_C_EQ_E] = c_eq, c_eq * (g.lambda1 * g.lh)
    prm[sm.PRM_K1], prm[sm.PRM_K2] = g.k1, g.k2
    prm[sm.PRM_EPS], prm[sm.PRM_C], prm[sm.PRM_ETA], prm[sm.PRM_R] = g.epsilon, g.c, g.eta, g.r
    prm[sm.PRM_W1], prm[sm.PRM_W2] = g.w1, g.w2
    prm[sm.PRM_LIMIT] = np.inf if leg_force_limit is None else leg_force_limit
    prm[sm.PRM_VEL_TAU] = g.velocity_filter_s
    return prm


_NO_SATURATION = (False,) * 6


def _factory(observer: str, law: str) -> ControllerFactory:
    def make(name: str, gains: Gains, dynamics: NominalModel, period: float,
             leg_force_limit: float | None = None) -> SlidingModeController:
        return SlidingModeController(name, gains, dynamics, period, observer, law,
                                     leg_force_limit)
    return make


CONTROLLERS: dict[str, ControllerFactory] = {
    "nftsmc": _factory("difference", "nrl"),
    "ftc-nftsmc1": _factory("eso1", "nrl"),
    "proposed": _factory("eso2", "nrl"),
    "ftc-nftsmc2-qprl": _factory("eso2", "qprl"),
    "ftc-nftsmc2-dprl": _factory("eso2", "dprl"),
}


def make_controller(name: str, gains: Gains, dynamics: NominalModel, period: float,
                    leg_force_limit: float | None = None) -> Controller:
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
