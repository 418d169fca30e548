"""The hardware backend on the emulators: the real driver stack against pty devices.

`EmulatedHardwareDevice` starts `drivers.emulators.process.EmulatorProcess`
(a MuJoCo Stewart device whose legs are MightyZap-like position servos, the
MightyZap bus and the RFT80 on pseudo-terminals, and the plant's real-time
clock, all in a spawned process) and opens `HardwareDevice` on its ports; it
owns the process and stops it in `close` (also when the open fails). Between
the two processes there are only the ptys, as with real hardware, plus the
simulated hand: `apply_handle_wrench` reaches the plant through shared
memory, standing in for a real hand on the handle, so scripted operators
work as on the simulated device. The emulators run in their own process so
that the control loop and the bus thread here do not compete with them for
one GIL (in one process that made replies and sensor frames late enough to
trip the safety). With `config.echo == "on"` the bus emulator echoes every
byte, as an RS-485 adapter whose receiver stays on while it sends; `min_gap_s`
makes it a strict bus that drops packets sent too soon after the previous one.
Only inside a daemon process (the UI's engine process), which multiprocessing
forbids to start children, do they run as threads here instead.
"""

from __future__ import annotations

import functools
import multiprocessing
from collections.abc import Sequence

import numpy as np

from app.devices.description import DeviceDescription
from app.devices.hardware import HardwareConfig, HardwareDevice, nominal_calibration
from app.errors import DeviceError
from drivers.calibration import LegCalibration
from drivers.emulators.hardware import EmulatedHardware, RunningEmulators
from drivers.emulators.process import EmulatorError, EmulatorProcess

EMULATOR_CHECK_TICKS = 10  # check the emulator process every 10 periods (10 ms)


class EmulatedHardwareDevice(HardwareDevice):
    """`HardwareDevice` on a fresh emulator; `calibration` is also the emulator's ground truth."""

    def __init__(self, desc: DeviceDescription, seed: int = 0,
                 config: HardwareConfig | None = None,
                 calibration: Sequence[LegCalibration] | None = None,
                 min_gap_s: float = 0.0) -> None:
        from drivers.emulators.mujoco_plant import MujocoPlant

        config = config or HardwareConfig()
        legs = tuple(calibration or nominal_calibration(desc))
        ids = [c.device_id for c in legs]
        echo = config.echo == "on"
        self.hardware: RunningEmulators
        if multiprocessing.current_process().daemon:
            # A daemon process (the UI's engine process) may not start children:
            # the emulators run as threads here, sharing this process's GIL.
            self.hardware = EmulatedHardware(
                MujocoPlant(desc, seed=seed), ids, legs, bus_baud=config.bus_baud,
                sensor_baud=config.sensor_baud, echo=echo, min_gap_s=min_gap_s).start()
        else:
            process = EmulatorProcess(
                functools.partial(MujocoPlant, desc, seed=seed), ids, legs,
                bus_baud=config.bus_baud, sensor_baud=config.sensor_baud, echo=echo,
                min_gap_s=min_gap_s)
            try:
                process.start()
            except EmulatorError as exc:
                raise DeviceError(f"emulated hardware: {exc}") from None
            self.hardware = process
        self._emulator_check = 0
        try:
            super().__init__(desc, self.hardware.actuator_port, self.hardware.sensor_port,
                             config, legs)
        except BaseException:
            self.hardware.stop()
            raise

    def read_leg_lengths(self) -> np.ndarray:
        self._emulator_check += 1
        if self._emulator_check >= EMULATOR_CHECK_TICKS:
            self._emulator_check = 0
            error = self.hardware.error
            if error is not None:
                raise self._failed(f"emulator failed: {error}")
        return super().read_leg_lengths()

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        self.hardware.apply_handle_wrench(wrench_world)

    def true_pose(self) -> np.ndarray:
        """The emulated platform's pose (MuJoCo ground truth, latest plant step)."""
        return self.hardware.true_pose()

    def close(self) -> None:
        try:
            super().close()
        finally:
            self.hardware.stop()
