"""Virtual legs: the force -> position model of the hardware backend.

The MightyZap is a position servo, so the controllers' leg forces drive six
virtual legs, and the servos follow the virtual legs' lengths. Each leg is a
mass-damper; the masses are coupled through the platform's nominal inertia
(leg coordinates of the nominal model, linearised at the reset pose X0):

    M_L l'' + b l' = tau - tau_g        M_L = J^-T M_o(X0) J^-1,   tau_g = J^-T G_o(X0)

so a controller tuned on the nominal model sees the plant it was tuned for
(a diagonal per-leg mass would not: M_L's off-diagonal terms are ~80 % of its
diagonal). tau_g is the leg force that holds the platform's weight at X0: a
constant force tau moves the legs as if tau - tau_g acted on M_L.

Integrated exactly (zero-order hold on tau) at the control period, then
pulled toward the measured lengths, l <- l + (dt / t_c) (l_meas - l), so the
virtual legs cannot drift from the real ones (t_c = `correction_time_s`;
a much shorter `off_correction_time_s` while forces are off, when the real
legs are the only truth). Lengths are clamped to the stroke, where the leg
stops (velocity 0).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from app.devices.description import DeviceDescription
from app.model.dynamics import NominalDynamics


@dataclass(frozen=True)
class VirtualLegConfig:
    damping_n_s_per_m: float = 5.0        # b, per leg [N s/m]
    correction_time_s: float = 0.2        # t_c toward the measured lengths, forces on [s]
    off_correction_time_s: float = 0.02   # t_c while forces are off [s]
    include_handle: bool = True           # nominal inertia with the sensor and handle folded in

    def __post_init__(self) -> None:
        if self.damping_n_s_per_m < 0:
            raise ValueError(f"damping {self.damping_n_s_per_m} N s/m must be >= 0")
        if self.correction_time_s <= 0 or self.off_correction_time_s <= 0:
            raise ValueError("correction times must be > 0 s")


class VirtualLegs:
    """Six coupled virtual legs [m, m/s], stepped at `period_s`."""

    def __init__(self, desc: DeviceDescription, period_s: float,
                 config: VirtualLegConfig = VirtualLegConfig()) -> None:
        self.config = config
        self.period_s = period_s
        self.geometry = desc.geometry()
        self.dynamics = NominalDynamics.from_description(desc, include_handle=config.include_handle)
        self.min_m, self.max_m = desc.actuator.min_length, desc.actuator.max_length
        self.lengths = self.geometry.leg_lengths(self.geometry.home)
        self.velocities = np.zeros(6)
        self.linearise(self.geometry.home)

    def linearise(self, pose: np.ndarray) -> None:
        """M_L, tau_g and the exact discretisation at `pose`."""
        M, _, G = self.dynamics.terms(np.asarray(pose, float), np.zeros(6))
        J_inv = np.linalg.inv(self.geometry.jacobian(pose))
        self.mass = J_inv.T @ M @ J_inv                  # M_L [kg]
        self.gravity_n = np.linalg.solve(self.geometry.jacobian(pose).T, G)  # tau_g [N]
        m_inv = np.linalg.inv(self.mass)
        a = np.zeros((12, 12))
        a[:6, 6:] = np.eye(6)
        a[6:, 6:] = -self.config.damping_n_s_per_m * m_inv
        b = np.zeros((12, 6))
        b[6:, :] = m_inv
        aug = np.zeros((18, 18))
        aug[:12, :12], aug[:12, 12:] = a, b
        phi = expm(aug * self.period_s)
        self._ad, self._bd = phi[:12, :12], phi[:12, 12:]

    def reset(self, lengths: np.ndarray, pose: np.ndarray) -> None:
        """At rest at `lengths` [m], linearised at `pose`."""
        self.linearise(pose)
        self.lengths = np.asarray(lengths, float).copy()
        self.velocities = np.zeros(6)

    def step(self, tau: np.ndarray, measured: np.ndarray | None, forces_on: bool) -> None:
        """One period under leg forces `tau` [N] (0 when off), corrected toward `measured` [m]."""
        force = (tau if forces_on else np.zeros(6)) - self.gravity_n
        state = self._ad @ np.concatenate([self.lengths, self.velocities]) + self._bd @ force
        lengths, velocities = state[:6], state[6:]
        if measured is not None:
            t_c = self.config.correction_time_s if forces_on else self.config.off_correction_time_s
            lengths = lengths + min(1.0, self.period_s / t_c) * (measured - lengths)
        into_end = ((lengths <= self.min_m) & (velocities < 0)) | \
            ((lengths >= self.max_m) & (velocities > 0))
        velocities[into_end] = 0.0
        self.lengths = np.clip(lengths, self.min_m, self.max_m)
        self.velocities = velocities
