"""The whole emulated device: one plant, the MightyZap bus and the RFT80 on their ptys,
and the real-time clock that steps the plant. Used by `haptic-teleop hw emulate` and the
emulated hardware backend.

    with EmulatedHardware.for_device(desc) as hw:
        bus = MightyZapBus(hw.actuator_port); sensor = RftSensor(hw.sensor_port)
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS, SENSOR_BAUD
from drivers.calibration import LegCalibration
from drivers.emulators.mightyzap_bus import MightyZapBusEmulator
from drivers.emulators.plant import LockedPlant, Plant, PlantClock, handle_plant
from drivers.emulators.rft80 import Rft80Emulator


class RunningEmulators(Protocol):
    """Running emulators as their user sees them, in this process (`EmulatedHardware`) or in
    their own (`drivers.emulators.process.EmulatorProcess`)."""

    @property
    def actuator_port(self) -> str:
        """The MightyZap bus's pty path."""

    @property
    def sensor_port(self) -> str:
        """The RFT80's pty path."""

    @property
    def error(self) -> BaseException | str | None:
        """Why the emulators stopped serving (the exception or its text); None while they do."""

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        """A simulated hand on the handle [N, N m], base frame (a `HandlePlant` only)."""

    def true_pose(self) -> np.ndarray:
        """The platform's true pose [m, rad] (a `HandlePlant` only)."""

    def stop(self) -> None:
        """Stop every emulator (idempotent)."""


class EmulatedHardware:
    """Plant + bus + sensor + clock. `ids[i]` drives leg i; `truths` maps counts to length;
    `echo` and `min_gap_s` as in `MightyZapBusEmulator`."""

    def __init__(self, plant: Plant, ids: Sequence[int] = ACTUATOR_IDS,
                 truths: Sequence[LegCalibration] | None = None, bus_baud: int = ACTUATOR_BAUD,
                 sensor_baud: int = SENSOR_BAUD, wire_time: bool = False,
                 clock_period_s: float = 0.002, run_clock: bool = True, echo: bool = False,
                 min_gap_s: float = 0.0) -> None:
        self.plant = plant if isinstance(plant, LockedPlant) else LockedPlant(plant)
        self.bus = MightyZapBusEmulator(self.plant, ids, truths, baud=bus_baud,
                                        wire_time=wire_time, echo=echo, min_gap_s=min_gap_s)
        self.sensor = Rft80Emulator(self.plant, baud=sensor_baud, wire_time=wire_time)
        self.clock = PlantClock(self.plant, clock_period_s) if run_clock else None

    @staticmethod
    def for_device(desc: Any, ids: Sequence[int] = ACTUATOR_IDS, seed: int = 0,
                   **kwargs: Any) -> EmulatedHardware:
        """The MuJoCo device of a device description, nominal counts maps."""
        from drivers.emulators.mujoco_plant import MujocoPlant  # MuJoCo only when asked

        act = desc.actuator
        truths = [LegCalibration.nominal(leg, i, act.min_length, act.max_length)
                  for leg, i in enumerate(ids)]
        return EmulatedHardware(MujocoPlant(desc, seed=seed), ids, truths, **kwargs)

    @property
    def actuator_port(self) -> str:
        return self.bus.path

    @property
    def sensor_port(self) -> str:
        return self.sensor.path

    @property
    def error(self) -> BaseException | None:
        """The first failure of a background thread, if any."""
        clock_error = self.clock.error if self.clock else None
        return self.bus.error or self.sensor.error or clock_error

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        """A simulated hand on the handle [N, N m], base frame (a `HandlePlant` only)."""
        inner = handle_plant(self.plant.inner, "apply_handle_wrench")
        with self.plant.lock:
            inner.apply_handle_wrench(wrench_world)

    def true_pose(self) -> np.ndarray:
        """The platform's true pose [m, rad] (a `HandlePlant` only)."""
        inner = handle_plant(self.plant.inner, "true_pose")
        with self.plant.lock:
            return inner.pose()

    def start(self) -> EmulatedHardware:
        self.bus.start()
        self.sensor.start()
        if self.clock:
            self.clock.start()
        return self

    def stop(self) -> None:
        if self.clock:
            self.clock.stop()
        self.bus.stop()
        self.sensor.stop()

    def __enter__(self) -> EmulatedHardware:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()
