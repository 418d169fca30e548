"""The emulators' plant as the MuJoCo Stewart device: each leg a MightyZap-like position servo.

`sim.mjcf`'s builder has force actuators only (no servo option), so the
servo law runs here, every 1 ms MuJoCo step, and commands
`MujocoDevice.set_leg_forces`:

    ref  <- ref + clip(goal - ref, ±speed·dt)          (Goal Speed: rate limit)
    F     = clip(kp·(ref - x) + ki·∫(ref - x) - kd·ẋ, ±force_limit)   (Goal Current)

with force 0 while Force is off (the rod back-drivable, as on the 17 N
model, which has no self-lock). The device also clips every leg force to the
actuator's max applicable force (34 N for the 12Lf-17F-90), below the 60 N
stall force of the default 800 mA; a lower Goal Current lowers the limit.
The gains give a stiff, well-damped servo (ωn ≈ 180 rad/s, ζ ≈ 0.9 on
≈0.15 kg per leg; the integral, clamped to the force limit, removes the
gravity sag); the real controller's gains are not documented.

The sensor wrench is MuJoCo's handle-on-sensor wrench plus the sensor's
Gaussian noise from the device description; the RFT80 emulator quantizes it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from drivers.mightyzap_model import NO_LOAD_SPEED_MPS, stall_force_n
from sim.mujoco_device import MujocoDevice


class MujocoPlant:
    """`Plant` on a `sim.mujoco_device.MujocoDevice` built from `desc`."""

    def __init__(self, desc: Any, kp_n_per_m: float = 5000.0, kd_n_s_per_m: float = 50.0,
                 ki_n_per_m_s: float = 50000.0, seed: int = 0, ft_noise: bool = True) -> None:
        self.device = MujocoDevice(desc, seed=seed, ft_noise=False)
        self.n_legs = 6
        self.kp, self.kd, self.ki = kp_n_per_m, kd_n_s_per_m, ki_n_per_m_s
        self._integral = np.zeros(6)  # ∫(ref - x) dt [m s]
        self.dt = self.device.period
        x = self.device.leg_lengths()
        self._goal = x.copy()
        self._ref = x.copy()
        self._speed = np.full(6, NO_LOAD_SPEED_MPS)
        self._limit = np.full(6, stall_force_n(800))
        self._on = np.ones(6, dtype=bool)
        self._force = np.zeros(6)
        self._min, self._max = desc.actuator.min_length, desc.actuator.max_length
        sen = desc.sensor
        self._noise_std = np.array([sen.force_noise] * 3 + [sen.torque_noise] * 3) \
            if ft_noise else np.zeros(6)
        self._rng = np.random.default_rng(seed)

    def set_goal(self, leg: int, length_m: float, speed_mps: float, force_limit_n: float) -> None:
        self._goal[leg] = min(max(length_m, self._min), self._max)
        self._speed[leg] = max(speed_mps, 0.0)
        self._limit[leg] = max(force_limit_n, 0.0)

    def set_force_enabled(self, leg: int, on: bool) -> None:
        if on and not self._on[leg]:
            self._ref[leg] = self.device.leg_lengths()[leg]  # no jump when force comes back
        self._on[leg] = on

    def step(self, dt_s: float) -> None:
        for _ in range(max(1, int(round(dt_s / self.dt)))):
            x = self.device.leg_lengths()
            v = self.device.leg_velocities()
            reach = self._speed * self.dt
            self._ref += np.clip(self._goal - self._ref, -reach, reach)
            self._ref[~self._on] = x[~self._on]
            error = self._ref - x
            wind = self._limit / self.ki if self.ki > 0 else np.zeros(6)
            self._integral = np.clip(self._integral + error * self.dt, -wind, wind)
            self._integral[~self._on] = 0.0
            f = self.kp * error + self.ki * self._integral - self.kd * v
            f = np.clip(f, -self._limit, self._limit)
            f[~self._on] = 0.0
            self._force = f
            self.device.set_leg_forces(f)
            self.device.step()

    def lengths_m(self) -> np.ndarray:
        return self.device.leg_lengths()

    def velocities_mps(self) -> np.ndarray:
        return self.device.leg_velocities()

    def leg_forces_n(self) -> np.ndarray:
        limit = self.device.desc.actuator.max_force
        return np.clip(self._force, -limit, limit)

    def wrench_sensor(self) -> np.ndarray:
        w = self.device.handle_wrench_true()
        return w + self._rng.normal(0.0, 1.0, 6) * self._noise_std

    def pose(self) -> np.ndarray:
        """The platform's true pose [m, rad] (ground truth for tests)."""
        return self.device.pose()

    def apply_handle_wrench(self, wrench_world) -> None:
        """A simulated hand on the handle [N, N m], base frame (passed to the device)."""
        self.device.apply_handle_wrench(wrench_world)
