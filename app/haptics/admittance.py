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

from dataclasses import dataclass

import numpy as np

from app.control.observers import expm
from app.core import admittance as kernels
from app.model.kinematics import StewartGeometry, stroke_message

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


class Admittance:
    """Discrete admittance filter for control period `dt` [s] (kernel:
    `app.core.admittance`); `state` holds x_r, x_r' and the last full check."""

    def __init__(self, config: AdmittanceConfig, geometry: StewartGeometry, dt: float) -> None:
        self.config, self.geometry, self.dt = config, geometry, dt
        M, B, K = (np.array(config.mass), np.array(config.damping), np.array(config.stiffness))
        # Per axis: [x, v]' = A [x, v] + b w, exact ZOH via the augmented exponential.
        self.coef = np.empty((6, 10))
        for i in range(6):
            aug = np.zeros((3, 3))
            aug[:2, :2] = [[0.0, 1.0], [-K[i] / M[i], -B[i] / M[i]]]
            aug[1, 2] = 1.0 / M[i]
            E = expm(aug * dt)
            self.coef[i] = [*E[:2, :2].ravel(), *E[:2, 2], B[i], K[i], M[i],
                            1.0 if config.enabled[i] else 0.0]
        self.limits = np.array(config.limits, dtype=float)
        self.home = np.array(geometry.home)
        rb = float(np.max(np.linalg.norm(geometry.platform_joints, axis=1)))
        self.prm = np.array([config.workspace_margin, rb, geometry.min_length,
                             geometry.max_length], dtype=float)
        self.state = np.zeros(kernels.N_STATE)

    @property
    def x(self) -> np.ndarray:
        """x_r (6,) [m | rad]: the reference's offset from home."""
        return self.state[kernels.ST_X:kernels.ST_X + 6].copy()

    @property
    def v(self) -> np.ndarray:
        """x_r' (6,)."""
        return self.state[kernels.ST_V:kernels.ST_V + 6].copy()

    def reset(self) -> None:
        self.state[:] = 0.0

    def step(self, wrench_base: np.ndarray) -> Reference:
        """Advance one period under `wrench_base` (6,) held over it; return the reference."""
        out = np.empty(kernels.N_OUT)
        g = self.geometry
        kernels.step(self.coef, self.limits, self.home, self.prm, g.a, g.b, self.state,
                     np.asarray(wrench_base, dtype=float), out)
        return Reference(out[:6], out[6:12], out[12:18], self.clamp_message(out[18:]))

    def clamp_message(self, clamp: np.ndarray) -> str | None:
        """Why the kernel held the reference (its clamp fields: code, index, info (3,))."""
        code, index = int(clamp[0]), int(clamp[1])
        if code == kernels.AXIS_LIMIT:
            return f"{AXES[index]} offset limited to +-{self.config.limits[index]:g} {UNITS[index]}"
        if code == kernels.STROKE_LIMIT:
            return stroke_message(index, clamp[2:5])
        return None
