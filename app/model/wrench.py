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

from app.core import tick
from app.model.dynamics import GRAVITY
from sim.rotation import rotation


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
        out = np.empty(6)
        tick.handle_weight_sensor(self.packed(), np.ascontiguousarray(R, dtype=float).ravel(),
                                  out)
        return out

    def tare(self, readings_sensor: np.ndarray, pose: np.ndarray) -> None:
        """Set the bias from readings (n, 6) taken at rest at `pose` with the handle untouched."""
        mean = np.mean(np.atleast_2d(readings_sensor), axis=0)
        self.bias = mean - self.weight_sensor(rotation(pose[3:6]))

    def packed(self) -> np.ndarray:
        """[mass, COM height, gravity] for `app.core.tick.hand_wrench_base`."""
        return np.array([self.handle_mass, self.com_height, self.gravity], dtype=float)

    def hand_wrench_base(self, reading_sensor: np.ndarray, pose: np.ndarray) -> np.ndarray:
        """The hand's wrench [fx, fy, fz, mx, my, mz] in the base frame (6,)."""
        out = np.empty(6)
        tick.hand_wrench_base(self.packed(), self.bias, np.asarray(reading_sensor, dtype=float),
                              np.asarray(pose, dtype=float), out)
        return out
