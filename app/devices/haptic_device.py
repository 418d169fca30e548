"""The `HapticDevice` interface: what the haptic loop needs from a Stewart device.

Backends: the MuJoCo-simulated device (`sim.mujoco_device`, wrapped by
`app.devices.simulated`), the hardware device on MightyZap + RFT80 serial
drivers (`app.devices.hardware`), and the test mock. One contract test
(`tests/app/test_device_contract.py`) runs against every backend.

Frames and units: leg lengths are pin-to-pin [m], legs in thesis order 1..6
(index 0..5); the wrench is [fx, fy, fz (N), tx, ty, tz (N m)] in the F/T
sensor frame, as the sensor reports it: the wrench the handle applies to the sensor (a
push along +x reads +fx), before tare.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass, field

import numpy as np

from app.errors import InputError

DEFAULT_PERIOD_S = 0.001              # the thesis's 1 kHz haptic loop
PERIOD_RANGE_S = (0.0001, 0.005)      # 10 kHz .. 200 Hz: the observers need dt <= mu
PERIOD_SIM_ONLY = ("only the simulated device takes a period; the hardware's rate follows "
                   "its bus timing profile")


def check_period(period: float, where: str = "device period") -> float:
    """`period` [s] if it is in PERIOD_RANGE_S, else an InputError naming `where`."""
    lo, hi = PERIOD_RANGE_S
    if not lo <= period <= hi:
        raise InputError(f"{where} {period!r} s: must be in {lo:g}..{hi:g} s "
                         f"(1 ms is the thesis's 1 kHz; 0.0002 s gives 5 kHz)")
    return float(period)


@dataclass(frozen=True)
class WrenchReading:
    """One F/T sample in the sensor frame."""

    wrench_sensor: np.ndarray                 # (6,) [N, N m]
    overload: tuple[bool, ...] = field(default=(False,) * 6)  # per axis fx..tz

    @property
    def any_overload(self) -> bool:
        return any(self.overload)


class HapticDevice(ABC):
    """A Stewart device driven by leg forces and read through leg lengths and an F/T sensor.

    Call order per control period: read_leg_lengths / read_wrench ->
    command_leg_forces -> step. `step` advances a simulation by one period or,
    on hardware, sends the command and waits for the next period.
    """

    period: float  # control period [s]

    @property
    @abstractmethod
    def time(self) -> float:
        """Device time since reset [s]."""

    @abstractmethod
    def reset(self, pose: np.ndarray | None = None) -> None:
        """Bring the device to rest at `pose` (default home) with forces off."""

    @abstractmethod
    def read_leg_lengths(self) -> np.ndarray:
        """Measured leg lengths (6,) [m], quantized as the actuators report them."""

    @abstractmethod
    def read_wrench(self) -> WrenchReading:
        """The F/T sensor's latest wrench in the sensor frame."""

    @abstractmethod
    def command_leg_forces(self, tau: np.ndarray) -> None:
        """Leg forces (6,) [N] for the next period, + extending. Clipped to the actuator limit."""

    @abstractmethod
    def step(self) -> None:
        """Advance to the next control period."""

    @abstractmethod
    def forces_off(self) -> None:
        """Safe state of the actuators: no force commanded (hardware: torque off)."""

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        """Push the handle with a simulated hand: [fx, fy, fz, tx, ty, tz] in the base frame,
        at the handle's COM. Only devices with a simulated handle support it."""
        raise NotImplementedError(f"{type(self).__name__} has a real handle: a hand pushes it")

    def true_pose(self) -> np.ndarray | None:
        """The platform's actual pose (6,) [m, rad] where the backend knows it (a simulated
        plant's ground truth), else None: a real device has only its encoders."""
        return None

    @property
    def supports_virtual_hand(self) -> bool:
        return type(self).apply_handle_wrench is not HapticDevice.apply_handle_wrench

    def close(self) -> None:
        """Release the device (ports, threads). Forces off first."""
        self.forces_off()
