"""The MuJoCo-simulated device as a `HapticDevice` backend (1 ms by default; any period
in `app.devices.haptic_device.PERIOD_RANGE_S`, 0.2 ms for 5 kHz texture rendering)."""

from __future__ import annotations

import numpy as np

from app.devices.description import DeviceDescription
from app.devices.haptic_device import DEFAULT_PERIOD_S, HapticDevice, WrenchReading, check_period
from sim.mujoco_device import MujocoDevice


class SimulatedDevice(HapticDevice):
    """`HapticDevice` on `sim.mujoco_device.MujocoDevice` (1 ms physics step).

    seed: seeds the sensor noise; leg_noise_counts: encoder noise std [counts];
    ft_noise: F/T noise on or off; period: control period = physics step [s].
    """

    def __init__(self, desc: DeviceDescription | None = None, seed: int = 0,
                 leg_noise_counts: float = 0.0, ft_noise: bool = True,
                 period: float = DEFAULT_PERIOD_S) -> None:
        self.desc = desc or DeviceDescription.default()
        self.plant = MujocoDevice(self.desc, seed=seed, leg_noise_counts=leg_noise_counts,
                                  ft_noise=ft_noise, timestep=check_period(period))
        self.period = self.plant.period

    @property
    def time(self) -> float:
        return self.plant.time

    def reset(self, pose: np.ndarray | None = None) -> None:
        self.plant.reset(pose)

    def read_leg_lengths(self) -> np.ndarray:
        return self.plant.read_leg_lengths()

    def read_wrench(self) -> WrenchReading:
        wrench, overload = self.plant.read_wrench()
        return WrenchReading(wrench, overload)

    def command_leg_forces(self, tau: np.ndarray) -> None:
        self.plant.set_leg_forces(tau)

    def step(self) -> None:
        self.plant.step()

    def forces_off(self) -> None:
        self.plant.set_leg_forces(np.zeros(6))

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        self.plant.apply_handle_wrench(wrench_world)

    def true_pose(self) -> np.ndarray:
        return self.plant.pose()
