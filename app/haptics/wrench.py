"""From the F/T reading to the hand's wrench in the base frame.

The sensor reports the wrench the handle applies to it, in the sensor frame,
about the sensing point (`sim.mujoco_device` documents the sign), plus an
unknown bias. At rest that is the handle's weight. The hand's wrench is

    w_hand_base = R (reading - bias) - w_weight_base

with R the platform's rotation (the sensor is fixed to the platform, axes
aligned) and w_weight_base = [f_w; (R c) x f_w], f_w = [0, 0, -m_h g], c the
handle's COM above the sensing point. Tare, with the handle untouched, solves
for the bias at a known pose, so a later tilt still subtracts the right weight.
The handle's own inertia (a few grams under the hand) is not compensated.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.dynamics import GRAVITY
from app.kinematics import rotation


@dataclass
class HandleWrench:
    """handle_mass [kg]; com_height: handle COM above the sensing point [m]."""

    handle_mass: float
    com_height: float
    gravity: float = GRAVITY
    bias: np.ndarray = field(default_factory=lambda: np.zeros(6))  # sensor frame [N, N m]

    @staticmethod
    def from_description(desc) -> HandleWrench:
        return HandleWrench(desc.handle.mass, desc.handle.com_height)

    def weight_sensor(self, R: np.ndarray) -> np.ndarray:
        """The handle's weight as the sensor reads it at rotation R, sensor frame (6,)."""
        return np.array(self._weight_sensor(R.tolist()))

    def _weight_sensor(self, R: list) -> list[float]:
        # f = R.T [0, 0, -m g]; torque c x f with c = (0, 0, h). Plain floats: this runs at 1 kHz.
        mg, h = self.handle_mass * self.gravity, self.com_height
        fx, fy, fz = -mg * R[2][0], -mg * R[2][1], -mg * R[2][2]
        return [fx, fy, fz, -h * fy, h * fx, 0.0]

    def tare(self, readings_sensor: np.ndarray, pose: np.ndarray) -> None:
        """Set the bias from readings (n, 6) taken at rest at `pose` with the handle untouched."""
        mean = np.mean(np.atleast_2d(readings_sensor), axis=0)
        self.bias = mean - self.weight_sensor(rotation(pose[3:6]))

    def hand_wrench_base(self, reading_sensor: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """The hand's wrench [fx, fy, fz, mx, my, mz] in the base frame (6,)."""
        R = rotation(pose[3:6]).tolist()
        w = [r - b - g for r, b, g in zip(reading_sensor.tolist(), self.bias.tolist(),
                                          self._weight_sensor(R))]
        return np.array([R[0][0] * w[0] + R[0][1] * w[1] + R[0][2] * w[2],
                         R[1][0] * w[0] + R[1][1] * w[1] + R[1][2] * w[2],
                         R[2][0] * w[0] + R[2][1] * w[1] + R[2][2] * w[2],
                         R[0][0] * w[3] + R[0][1] * w[4] + R[0][2] * w[5],
                         R[1][0] * w[3] + R[1][1] * w[4] + R[1][2] * w[5],
                         R[2][0] * w[3] + R[2][1] * w[4] + R[2][2] * w[5]])
