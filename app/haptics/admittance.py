"""Admittance model (thesis eq. 43-44): handle wrench in, reference pose out.

Per axis i of [px, py, pz, roll, pitch, yaw]:

    M_i x_r'' + B_i x_r' + K_i x_r = w_i,     X_d = home + x_r

with w = [fx, fy, fz (N), mx, my, mz (N m)] the hand's wrench in the base frame
(torques about the sensing point). Discretized exactly for a wrench held over
each period (zero-order hold): the state-transition matrices are computed once.

Defaults: translation M = 1 kg, B = 70 N s/m, K = 800 N/m (the thesis; 8 N holds
the handle 10 mm off centre, damping ratio 1.24). Rotation, which the thesis
leaves open: M = 0.025 kg m^2, B = 1.75 N m s/rad, K = 20 N m/rad, the same
natural frequency (28.3 rad/s) and damping ratio, stiff enough that the torque
of an 8 N push 35 mm above the sensor (0.28 N m) tilts the handle by 0.8 deg.

The reference is kept inside a workspace the legs can reach (with a margin): a
wrench that would push it out is clamped at the boundary, velocity zeroed, and
the step reports `clamped` with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.control.observers import expm
from app.kinematics import StewartGeometry

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
UNITS = ("m", "m", "m", "rad", "rad", "rad")


@dataclass(frozen=True)
class AdmittanceConfig:
    """Per-axis mass [kg | kg m^2], damping [N s/m | N m s/rad], stiffness [N/m | N m/rad]."""

    mass: tuple[float, ...] = (1.0, 1.0, 1.0, 0.025, 0.025, 0.025)
    damping: tuple[float, ...] = (70.0, 70.0, 70.0, 1.75, 1.75, 1.75)
    stiffness: tuple[float, ...] = (800.0, 800.0, 800.0, 20.0, 20.0, 20.0)
    enabled: tuple[bool, ...] = (True,) * 6   # a disabled axis stays at home
    workspace_margin: float = 0.003           # keep legs this far inside their stroke [m]
    # Largest offset from home per axis [m | rad]: the ball joints' cone and the
    # handle's useful travel end long before the legs' stroke does sideways.
    limits: tuple[float, ...] = (0.03, 0.03, 0.03, 0.25, 0.25, 0.25)

    def __post_init__(self) -> None:
        for name in ("mass", "damping", "stiffness"):
            values = getattr(self, name)
            if len(values) != 6 or min(values) <= 0:
                raise ValueError(f"admittance {name}: expected 6 values > 0, got {values}")


@dataclass(frozen=True)
class Reference:
    """The reference for the inner loop: X_d (6,), its rate and acceleration."""

    pose: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    clamped: str | None = None  # why the reference was held at the workspace boundary


@dataclass
class Admittance:
    """Discrete admittance filter for control period `dt` [s]."""

    config: AdmittanceConfig
    geometry: StewartGeometry
    dt: float
    x: np.ndarray = field(default_factory=lambda: np.zeros(6))  # x_r [m | rad]
    v: np.ndarray = field(default_factory=lambda: np.zeros(6))  # x_r'

    def __post_init__(self) -> None:
        c = self.config
        self._M, self._B, self._K = (np.array(c.mass), np.array(c.damping), np.array(c.stiffness))
        # Per axis: [x, v]' = A [x, v] + b w, exact ZOH via the augmented exponential.
        self._Ad = np.empty((6, 2, 2))
        self._Bd = np.empty((6, 2))
        for i in range(6):
            aug = np.zeros((3, 3))
            aug[:2, :2] = [[0.0, 1.0], [-self._K[i] / self._M[i], -self._B[i] / self._M[i]]]
            aug[1, 2] = 1.0 / self._M[i]
            E = expm(aug * self.dt)
            self._Ad[i], self._Bd[i] = E[:2, :2], E[:2, 2]
        self._home = self.geometry.home
        self._limits = np.array(c.limits)
        self._rb = float(np.max(np.linalg.norm(self.geometry.platform_joints, axis=1)))
        self._checked = None
        # Per-axis coefficients as plain floats: six scalar updates beat numpy calls here.
        self._coef = [(*self._Ad[i].ravel().tolist(), *self._Bd[i].tolist(),
                       float(self._B[i]), float(self._K[i]), float(self._M[i]), bool(on))
                      for i, on in enumerate(c.enabled)]

    def reset(self) -> None:
        self.x = np.zeros(6)
        self.v = np.zeros(6)
        self._checked = None

    def step(self, wrench_base: np.ndarray) -> Reference:
        """Advance one period under `wrench_base` (6,) held over it; return the reference."""
        xs, vs, acc = [], [], []
        for (a00, a01, a10, a11, b0, b1, B, K, M, on), x0, v0, w in zip(
                self._coef, self.x.tolist(), self.v.tolist(), wrench_base.tolist()):
            w = w if on else 0.0
            x1 = a00 * x0 + a01 * v0 + b0 * w
            v1 = a10 * x0 + a11 * v0 + b1 * w
            xs.append(x1)
            vs.append(v1)
            acc.append((w - B * v1 - K * x1) / M)
        x, v = np.array(xs), np.array(vs)
        clamped = None
        over = [i for i, (xi, lim) in enumerate(zip(xs, self.config.limits)) if abs(xi) > lim]
        if over:
            i = over[0]
            clamped = f"{AXES[i]} offset limited to +-{self.config.limits[i]:g} {UNITS[i]}"
            x = np.clip(x, -self._limits, self._limits)
        if not self._surely_reachable(x.tolist() if over else xs):
            lengths = self.geometry.leg_lengths(self._home + x).tolist()
            reason = self.geometry.stroke_violation(lengths, self.config.workspace_margin)
            if reason:
                clamped = reason
                x = self._clamp(x)
            else:
                self._remember_margin(x, lengths)
        if clamped:
            v, acc = np.zeros(6), np.zeros(6)
        self.x, self.v = x, v
        return Reference(self._home + x, v, np.asarray(acc), clamped)

    def _remember_margin(self, x: np.ndarray, lengths: list[float]) -> None:
        """Store how far the legs (`lengths` at the reference x, just checked) are from
        their limits."""
        lo = self.geometry.min_length + self.config.workspace_margin
        hi = self.geometry.max_length - self.config.workspace_margin
        self._checked = (x.tolist(), min(min(lengths) - lo, hi - max(lengths)))

    def _surely_reachable(self, xs: list[float]) -> bool:
        """True when no leg can have reached its limit since the last full check.

        A leg's length changes by at most |dp|_1 + r_b |dtheta|_1 (r_b: the largest
        platform-joint radius), so a reference that moved less than the stored margin
        needs no inverse kinematics; this spares the check on almost every tick.
        """
        if self._checked is None:
            return False
        ref, margin = self._checked
        moved = (abs(xs[0] - ref[0]) + abs(xs[1] - ref[1]) + abs(xs[2] - ref[2])
                 + self._rb * (abs(xs[3] - ref[3]) + abs(xs[4] - ref[4]) + abs(xs[5] - ref[5])))
        return moved < margin

    def _clamp(self, x: np.ndarray) -> np.ndarray:
        """The point on the segment from the last reference to `x` at the workspace boundary."""
        lo, hi = 0.0, 1.0
        for _ in range(20):
            mid = (lo + hi) / 2
            trial = self.x + mid * (x - self.x)
            if self.geometry.workspace_violation(self._home + trial, self.config.workspace_margin):
                hi = mid
            else:
                lo = mid
        return self.x + lo * (x - self.x)
