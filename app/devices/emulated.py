"""The hardware backend on the emulators: the real driver stack against pty devices.

`EmulatedHardwareDevice` starts `drivers.emulators.EmulatedHardware` (a MuJoCo
Stewart device whose legs are MightyZap-like position servos, the MightyZap
bus and the RFT80 on pseudo-terminals) and opens `HardwareDevice` on its
ports; it owns the emulator and stops it in `close`. The emulated handle can
be pushed by a simulated hand (`apply_handle_wrench`), so scripted operators
work as on the simulated device.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from app.device_file import DeviceDescription
from app.devices.hardware import HardwareConfig, HardwareDevice, nominal_calibration
from drivers.calibration import LegCalibration
from drivers.emulators.hardware import EmulatedHardware


class EmulatedHardwareDevice(HardwareDevice):
    """`HardwareDevice` on a fresh emulator; `calibration` is also the emulator's ground truth."""

    def __init__(self, desc: DeviceDescription, seed: int = 0,
                 config: HardwareConfig | None = None,
                 calibration: Sequence[LegCalibration] | None = None) -> None:
        from drivers.emulators.mujoco_plant import MujocoPlant  # MuJoCo only when asked

        config = config or HardwareConfig()
        legs = tuple(calibration or nominal_calibration(desc))
        self.hardware = EmulatedHardware(
            MujocoPlant(desc, seed=seed), [c.device_id for c in legs], legs,
            bus_baud=config.bus_baud, sensor_baud=config.sensor_baud).start()
        try:
            super().__init__(desc, self.hardware.actuator_port, self.hardware.sensor_port,
                             config, legs)
        except BaseException:
            self.hardware.stop()
            raise

    def read_leg_lengths(self) -> np.ndarray:
        error = self.hardware.error
        if error is not None:
            raise self._failed(f"emulator failed: {type(error).__name__}: {error}")
        return super().read_leg_lengths()

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        plant = self.hardware.plant
        with plant.lock:
            plant.inner.apply_handle_wrench(np.asarray(wrench_world, float))

    def true_pose(self) -> np.ndarray:
        """The emulated platform's pose (MuJoCo ground truth)."""
        plant = self.hardware.plant
        with plant.lock:
            return plant.inner.device.pose()

    def close(self) -> None:
        try:
            super().close()
        finally:
            self.hardware.stop()

