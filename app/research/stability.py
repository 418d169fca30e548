"""Stability of the sampled control loop, linearized near the sliding surface, per axis.

Per generalized axis the loop is: plant x'' = kappa u (kappa = model-to-plant
inertia ratio on that axis, times the actuators' effectiveness 1 - rho), u held
over each period T (zero-order hold); the observer (ESO1, ESO2, or NFTSMC's
filtered difference) stepped exactly as in `app.control.observers` (x1 linear
between samples, u held); the control law linearized near s = 0, e = 0:

    s    ~ e + lambda2 e_dot                  (lambda1 e^(l/h): zero slope at 0;
                                               e_dot^(p/q) taken at unit slope)
    a_eq ~ Xd_ddot + e_dot / (lambda2 p/q)
    u    = a_eq + K s - x3_hat,  K = k3(0)/eta + k2 (the NRL's slope at s = 0)

so u = -K x - (K lambda2 + 1/(lambda2 p/q)) x2_hat - x3_hat about a resting
reference. The state per axis is [x, v, observer state, x at the last tick,
u of the last tick]; the loop is stable when every eigenvalue of its one-period
map lies inside the unit circle. `margin` = 1 - the largest pole radius; the
slowest mode's decay rate -ln(radius)/T [1/s] says the same independent of T,
and a set whose slowest mode decays or grows slower than 1/s is flagged as near
the boundary (the linearization cannot be trusted that close: the fractional
powers it replaces matter there).

Continuous-time intuition (ESO2, alpha1 = alpha2 = 1, kappa = 1, without the
surface's damping): the Routh condition is K mu^2 < 1, the bound the thesis's
experiment gains (k2 = 400, mu = 0.09: 3.2) break; the damping terms move the
boundary, which the analysis computes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from app.control.gains import Gains
from app.control.observers import expm

if TYPE_CHECKING:
    from app.devices.description import DeviceDescription

NEAR_DECAY_PER_S = 1.0  # |decay rate| of the slowest mode below which a set is near the boundary
SUPPORTED = {"nftsmc": "difference", "ftc-nftsmc1": "eso1", "proposed": "eso2"}


class StabilityError(ValueError):
    """A controller the analysis does not cover."""


@dataclass(frozen=True)
class AxisResult:
    kappa: float               # model-to-plant inertia ratio x effectiveness
    radius: float              # largest closed-loop pole radius
    radii: tuple[float, ...]   # all pole radii, descending
    reaching_slope: float      # K [1/s^2 per unit s]

    @property
    def margin(self) -> float:
        return 1.0 - self.radius


def decay_rate(radius: float, period: float) -> float:
    """Continuous-time decay rate of a mode of pole radius `radius` [1/s] (< 0: it grows)."""
    return -math.log(radius) / period if radius > 0 else math.inf


@dataclass(frozen=True)
class Analysis:
    controller: str
    period: float
    axes: dict[str, AxisResult]

    @property
    def margin(self) -> float:
        return min(a.margin for a in self.axes.values())

    @property
    def stable(self) -> bool:
        return self.margin > 0.0

    @property
    def decay_rate_per_s(self) -> float:
        """Decay rate of the slowest mode over all axes [1/s] (< 0: it grows)."""
        return decay_rate(max(a.radius for a in self.axes.values()), self.period)

    @property
    def near_boundary(self) -> bool:
        return abs(self.decay_rate_per_s) < NEAR_DECAY_PER_S

    def to_json(self) -> dict:
        return {"stable": self.stable, "margin": self.margin, "near_boundary": self.near_boundary,
                "decay_rate_per_s": self.decay_rate_per_s,
                "controller": self.controller, "period_s": self.period,
                "axes": {k: {"kappa": a.kappa, "pole_radius": a.radius, "margin": a.margin,
                             "decay_rate_per_s": decay_rate(a.radius, self.period),
                             "radii": list(a.radii), "reaching_slope": a.reaching_slope}
                         for k, a in self.axes.items()}}


def reaching_slope(g: Gains) -> float:
    """dR/ds of the NRL reaching term at s = 0: k3(0)/eta + k2."""
    k3 = 2.0 * g.k1 / (g.epsilon + (1.0 - g.epsilon) * math.exp(g.c))
    return k3 / g.eta + g.k2


def _observer_matrices(kind: str, g: Gains
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Continuous observer dz/dt = A z + bx x1 + bu u, [x2_hat, x3_hat] = C z + d x1."""
    if kind == "eso1":
        mu = g.mu
        a1, a2, a3 = g.eso1_alpha1 / mu, g.eso1_alpha2 / mu**2, g.eso1_alpha3 / mu**3
        return (np.array([[-a1, 1, 0], [-a2, 0, 1], [-a3, 0, 0]], float),
                np.array([a1, a2, a3]), np.array([0.0, 1, 0]),
                np.array([[0.0, 1, 0], [0, 0, 1]]), np.zeros(2))
    a1, a2 = g.eso2_alpha1 / g.mu, g.eso2_alpha2 / g.mu
    A = np.array([[-a1, 0], [-a2 * a1, -a2]])
    return A, np.array([a1, a2 * a1]), np.array([0.0, 1]), A.copy(), np.array([a1, a2 * a1])


def _observer_step(kind: str, g: Gains, T: float) -> tuple[np.ndarray, ...]:
    """One-period map: z_k = Phi z + gp x_prev + gn x_now + gu u; y = C z_k + d x_now."""
    if kind == "difference":
        tau = g.velocity_filter_s
        return (np.array([[tau / (tau + T)]]), np.array([-1 / (tau + T)]),
                np.array([1 / (tau + T)]), np.zeros(1), np.array([[1.0], [0.0]]), np.zeros(2))
    A, bx, bu, C, d = _observer_matrices(kind, g)
    n = len(bx)
    m = np.zeros((n + 3, n + 3))
    m[:n, :n], m[:n, n], m[:n, n + 1], m[n, n + 2] = A, bx, bu, 1.0
    e = expm(m * T)
    phi, g_x, g_u, g_w = e[:n, :n], e[:n, n], e[:n, n + 1], e[:n, n + 2] / T
    return phi, g_x - g_w, g_w, g_u, C, d


def axis_map(kind: str, g: Gains, T: float, kappa: float) -> np.ndarray:
    """The closed loop's one-period state map of one axis (see the module docstring)."""
    phi, gp, gn, gu, C, d = _observer_step(kind, g, T)
    n = phi.shape[0]
    K = reaching_slope(g)
    kd = K * g.lambda2 + 1.0 / (g.lambda2 * g.pq)
    # state: [x, v, z (n), x_prev, u_prev]
    N = n + 4
    ix, iv, iz, ixp, iup = 0, 1, slice(2, 2 + n), 2 + n, 3 + n
    Z = np.zeros((n, N))                     # z_k in terms of the state
    Z[:, iz] = phi
    Z[:, ixp] = gp
    Z[:, ix] = gn
    Z[:, iup] = gu
    Y = C @ Z                                # [x2_hat, x3_hat]
    Y[:, ix] += d
    U = -kd * Y[0] - Y[1]                    # u_k
    U[ix] -= K
    out = np.zeros((N, N))
    out[ix, ix], out[ix, iv] = 1.0, T
    out[iv, iv] = 1.0
    out[ix] += kappa * T * T / 2 * U
    out[iv] += kappa * T * U
    out[iz] = Z
    out[ixp, ix] = 1.0
    out[iup] = U
    return out


def analyze(controller: str, gains: Gains, period: float, kappas: dict[str, float]) -> Analysis:
    """Pole radii per axis. kappas: axis name -> model-to-plant inertia ratio (x effectiveness)."""
    if controller not in SUPPORTED:
        raise StabilityError(f"stability analysis covers {', '.join(SUPPORTED)} (NRL "
                             f"controllers), not {controller!r}")
    kind = SUPPORTED[controller]
    axes = {}
    for axis, kappa in kappas.items():
        radii = np.sort(np.abs(np.linalg.eigvals(axis_map(kind, gains, period, kappa))))[::-1]
        axes[axis] = AxisResult(float(kappa), float(radii[0]), tuple(float(r) for r in radii),
                                reaching_slope(gains))
    return Analysis(controller, period, axes)


def inertia_ratios(desc: DeviceDescription, nominal: str, model_file: str | Path | None = None,
                   effectiveness: float = 1.0) -> dict[str, float]:
    """kappa per axis: the nominal model's diagonal mass over the plant's (the whole
    mechanism linearized at home, MuJoCo), times the actuators' effectiveness."""
    from app.haptics.tracking import AXES
    from app.model.dynamics import nominal_model

    home = desc.geometry().home
    plant = nominal_model(desc, "identified").terms(home, np.zeros(6))[0]
    model = nominal_model(desc, nominal, model_file=model_file).terms(home, np.zeros(6))[0]
    return {a: effectiveness * float(model[i, i] / plant[i, i]) for i, a in enumerate(AXES)}
