"""The test mock backend: an ideal rigid platform following its nominal model exactly.

    M_o(X) Xddot + V_o(X, Xdot) + G_o(X) = J(X).T tau + F_hand

No legs, no quantization, no noise: what the controllers assume. Integrated
semi-implicitly at the control period. The F/T sensor reads the hand's wrench
plus the handle's weight in the sensor frame, as the simulated sensor does.
Fast and exact, for unit tests of the loop and as the contract test's mock.
"""

from __future__ import annotations

import numpy as np

from app.devices.description import DeviceDescription
from app.devices.haptic_device import HapticDevice, WrenchReading
from app.errors import DeviceError
from app.model.dynamics import NominalDynamics
from app.model.wrench import HandleWrench
from sim.rotation import euler_rate_matrix, rotation


class IdealDevice(HapticDevice):
    """desc: device description; period: control period [s]."""

    def __init__(self, desc: DeviceDescription | None = None, period: float = 0.001) -> None:
        self.desc = desc or DeviceDescription.default()
        self.geometry = self.desc.geometry()
        self.dynamics = NominalDynamics.from_description(self.desc, include_handle=True)
        self.weight = HandleWrench.from_description(self.desc)
        self.period = period
        self._max_force = self.desc.actuator.max_force
        self.reset()

    @property
    def time(self) -> float:
        return self._t

    def reset(self, pose: np.ndarray | None = None) -> None:
        self.x = np.array(self.geometry.home if pose is None else pose, float)
        self.v = np.zeros(6)
        self.tau = np.zeros(6)
        self.hand = np.zeros(6)
        self._t = 0.0

    def read_leg_lengths(self) -> np.ndarray:
        return self.geometry.leg_lengths(self.x)

    def read_wrench(self) -> WrenchReading:
        """Handle-on-sensor wrench: hand + weight, sensor frame, about the sensing point."""
        R = rotation(self.x[3:])
        f = R.T @ self.hand[:3]
        c = np.array([0.0, 0.0, self.desc.handle.com_height])
        hand = np.concatenate([f, np.cross(c, f) + R.T @ self.hand[3:]])
        return WrenchReading(hand + self.weight.weight_sensor(R))

    def command_leg_forces(self, tau: np.ndarray) -> None:
        self.tau = np.clip(tau, -self._max_force, self._max_force)

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        self.hand = np.asarray(wrench_world, float)

    def step(self) -> None:
        M, V, G = self.dynamics.terms(self.x, self.v)
        J = self.geometry.jacobian(self.x)
        E = euler_rate_matrix(self.x[3:])
        hand = np.concatenate([self.hand[:3], E.T @ self.hand[3:]])
        acc = np.linalg.solve(M, J.T @ self.tau + hand - V - G)
        self.v = self.v + self.period * acc
        self.x = self.x + self.period * self.v
        self._t += self.period
        reason = self.geometry.workspace_violation(self.x)
        if reason or not np.all(np.isfinite(self.x)):
            raise DeviceError(f"ideal platform out of reach: {reason or 'non-finite state'}")

    def forces_off(self) -> None:
        self.tau = np.zeros(6)

    def true_pose(self) -> np.ndarray:
        return self.x.copy()
