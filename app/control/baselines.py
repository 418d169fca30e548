"""Outside baselines behind the controllers' interface: computed torque and super-twisting.

Neither has an observer: like NFTSMC they see the pose by FK of the leg lengths
and its velocity by the same filtered difference (time constant
`Gains.velocity_filter_s`), and they use the same nominal model M_o, V_o, G_o.
So against the thesis's controllers they show what the sliding mode and the
ESO add. Per axis, with e = X_d - X and e_dot = Xd_dot - v:

- computed-torque (PD plus model feedforward; e.g. Craig, Introduction to
  Robotics, Ch. 10):  a = Xd_ddot + Kd e_dot + Kp e;  reported s = e_dot + (Kp/Kd) e.
- super-twisting (Levant, Int. J. Control 58(6), 1993; the form of Moreno &
  Osorio, CDC 2008), on the linear surface sigma = e_dot + c e:
      a = Xd_ddot + c e_dot + k1 |sigma|^(1/2) sgn(sigma) + w,   dw/dt = k2 sgn(sigma),
  so that d sigma/dt = -k1 |sigma|^(1/2) sgn(sigma) - w - x3 with x3 the lumped
  disturbance (eq. 10): w converges to -x3 when |d x3/dt| < k2 (a continuous
  control whose integral term does the observer's work). w is integrated by
  forward Euler at the control period; it is not wound up while a leg saturates.

Then F = M_o a + V_o + G_o and tau = J^-T F, clipped to the leg-force limit as
in `SlidingModeController`; the acceleration command is recomputed from the
clipped forces. Gains: `Gains.ct_kp, ct_kd, sta_c, sta_k1, sta_k2` (how they were
chosen: `app.control.gains`).
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

import numpy as np

from app.control.controllers import (
    DISPLAY_NAMES,
    ControlError,
    ControllerFactory,
    ControlOutput,
    _solve1,
)
from app.control.gains import Gains
from app.control.observers import FilteredDifference, Observer
from app.model.dynamics import NominalModel

_ZEROS = np.zeros(6)
_ZEROS.setflags(write=False)
_NO_SATURATION: tuple[bool, ...] = (False,) * 6


class _PassiveController(ABC):
    """Shared part: filtered-difference velocity, nominal model, J^-T and the clip
    (an `app.control.controllers.Controller`)."""

    def __init__(self, name: str, gains: Gains, dynamics: NominalModel, period: float,
                 leg_force_limit: float | None = None) -> None:
        self.name = name
        self.display_name = DISPLAY_NAMES.get(name, name)
        self.gains = gains
        self.dynamics = dynamics
        self.period = float(period)
        self.leg_force_limit = None if leg_force_limit is None else float(leg_force_limit)
        self._velocity: Observer = FilteredDifference(gains.velocity_filter_s)
        self._u = np.zeros(6)

    @property
    def acceleration_command(self) -> np.ndarray:
        """u = M_o^-1 (F - V_o - G_o) of the last step (6,)."""
        return self._u

    def reset(self, pose: np.ndarray) -> None:
        """Start from rest at the measured `pose` (6,)."""
        self._velocity.reset(np.asarray(pose, dtype=float))
        self._u = np.zeros(6)

    def step(self, dt: float, pose_measured: np.ndarray, X_d: np.ndarray, Xd_dot: np.ndarray,
             Xd_ddot: np.ndarray, J: np.ndarray) -> ControlOutput:
        """One control period (see `SlidingModeController.step` for the arguments)."""
        v, _ = self._velocity.step(dt, pose_measured, self._u)
        e = np.asarray(X_d, dtype=float) - pose_measured
        ed = np.asarray(Xd_dot, dtype=float) - v
        a, s = self._acceleration(dt, e, ed, np.asarray(Xd_ddot, dtype=float))
        M, V, G = self.dynamics.terms(pose_measured, v)
        F = M @ a + V + G
        tau = _solve1(J.T, F)
        peak = float(np.max(np.abs(tau)))
        if not math.isfinite(peak):
            raise ControlError("leg forces are not finite: the Jacobian is singular at pose "
                               f"{np.array2string(np.asarray(pose_measured), precision=4)}")
        saturated = _NO_SATURATION
        limit = self.leg_force_limit
        if limit is not None and peak > limit:
            saturated = tuple(bool(abs(t) > limit) for t in tau)
            tau = np.clip(tau, -limit, limit)
            F = J.T @ tau
            a = np.linalg.solve(M, F - V - G)
        self._after_step(dt, s, saturated)
        self._u = a
        return ControlOutput(F, tau, s, v, _ZEROS, saturated)

    @abstractmethod
    def _acceleration(self, dt: float, e: np.ndarray, ed: np.ndarray,
                      add: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(acceleration command a (6,), sliding variable s (6,)) for this period."""

    def _after_step(self, dt: float, s: np.ndarray,  # noqa: B027 - a hook, empty by default
                    saturated: tuple[bool, ...]) -> None:
        """Advance internal states once the command is known (nothing by default)."""


class ComputedTorque(_PassiveController):
    """PD plus nominal-model feedforward (see the module docstring)."""

    def _acceleration(self, dt: float, e: np.ndarray, ed: np.ndarray,
                      add: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.gains
        return add + g.ct_kd * ed + g.ct_kp * e, ed + (g.ct_kp / g.ct_kd) * e


class SuperTwisting(_PassiveController):
    """Levant's super-twisting algorithm on a linear surface (see the module docstring)."""

    def reset(self, pose: np.ndarray) -> None:
        super().reset(pose)
        self._w = np.zeros(6)
        self._sign = np.zeros(6)

    def _acceleration(self, dt: float, e: np.ndarray, ed: np.ndarray,
                      add: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        g = self.gains
        sigma = ed + g.sta_c * e
        self._sign = np.sign(sigma)
        return add + g.sta_c * ed + g.sta_k1 * np.sqrt(np.abs(sigma)) * self._sign + self._w, sigma

    def _after_step(self, dt: float, s: np.ndarray, saturated: tuple[bool, ...]) -> None:
        if not any(saturated):  # no integral wind-up against the force limit
            self._w = self._w + dt * self.gains.sta_k2 * self._sign


def _factory(cls: type[_PassiveController]) -> ControllerFactory:
    def make(name: str, gains: Gains, dynamics: NominalModel, period: float,
             leg_force_limit: float | None = None) -> _PassiveController:
        return cls(name, gains, dynamics, period, leg_force_limit)
    return make


BASELINES: dict[str, ControllerFactory] = {
    "computed-torque": _factory(ComputedTorque),
    "super-twisting": _factory(SuperTwisting),
}
