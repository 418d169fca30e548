"""The hardware backend's parameters (`HardwareConfig`), run figures (`HardwareStats`)
and the nominal counts map; see `app.devices.hardware` for what they mean."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from app.devices.description import DeviceDescription
from app.devices.virtual_legs import VirtualLegConfig
from app.errors import InputError
from drivers import mightyzap_model as mz
from drivers import rft_protocol as rp
from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS, SENSOR_BAUD
from drivers.bus_timing import (
    DEFAULT_READ_GAP_S,
    DEFAULT_TURNAROUND_S,
    DEFAULT_WRITE_GAP_S,
    SCHEDULING_MARGIN_S,
    BusProfile,
)
from drivers.calibration import LegCalibration
from drivers.errors import DriverInputError
from drivers.mightyzap import ECHO_MODES


@dataclass(frozen=True)
class HardwareConfig:
    bus_baud: int = ACTUATOR_BAUD            # actuator RS-485 [bps]
    echo: str = "auto"                       # RS-485 adapter echo: auto (detect), on, off
    write_gap_s: float = DEFAULT_WRITE_GAP_S  # bus quiet after a write-only packet [s]
    read_gap_s: float = DEFAULT_READ_GAP_S   # bus quiet after a reply [s]
    sensor_baud: int = SENSOR_BAUD           # F/T UART [bps]
    # F/T output rate [Hz]: the most the sensor baud allows (333 Hz at 115200 bps)
    sensor_rate_hz: int = rp.MAX_RATE_FOR_BAUD[SENSOR_BAUD]
    sensor_filter_hz: int | None = 100       # sensor low-pass cutoff [Hz], None = off
    sensor_model: str | None = "RFT80-6A01"  # model-name prefix to insist on (dividers 50/1000)
    bus_timeout_s: float | None = None       # reply timeout per request [s]; None = computed
    scheduling_margin_s: float = SCHEDULING_MARGIN_S  # of the computed reply timeout [s]
    bus_retries: int = 1
    turnaround_s: float = DEFAULT_TURNAROUND_S  # per exchange, return delay + adapter [s]
    bus_rate_hz: float | None = None         # bus cycles [Hz]; None = the computed maximum
    goal_speed_mps: float = mz.NO_LOAD_SPEED_MPS  # servo speed limit [m/s]
    force_margin_n: float = 20.0             # goal current: stall force >= |tau| + margin [N]
    min_force_n: float = 8.0                 # ... and >= this [N]
    late_tolerance_s: float = 0.002          # a period overrunning by more is a missed deadline
    max_late_streak: int = 20                # consecutive missed deadlines -> fault
    hold_s: float = 0.5                      # after a fault: hold, then force off [s]
    watchdog_s: float = 1.0                  # no `step` for this long -> forces off [s]
    sensor_timeout_s: float = 0.1            # no F/T frame for this long -> fault [s]
    actuator_timeout_s: float = 0.35         # no position from an actuator this long -> fault
    reset_timeout_s: float = 5.0             # to reach the reset pose [s]
    reset_tolerance_counts: int = 1          # reached = within this many counts
    first_data_timeout_s: float = 2.0        # after reset: every actuator and the sensor [s]
    legs: VirtualLegConfig = VirtualLegConfig()

    def __post_init__(self) -> None:
        if self.echo not in ECHO_MODES:
            raise InputError(f"echo {self.echo!r}: expected one of {', '.join(ECHO_MODES)}")
        try:
            self.profile  # noqa: B018 - validates the gaps once, here
        except DriverInputError as exc:
            raise InputError(str(exc)) from None

    @property
    def profile(self) -> BusProfile:
        """The bus timing profile: gaps and turnaround."""
        return BusProfile(self.write_gap_s, self.read_gap_s, self.turnaround_s)


@dataclass(frozen=True)
class HardwareStats:
    ticks: int              # control periods since reset
    wall_s: float           # wall time since reset [s]
    bus_cycles: int         # bus cycles since reset
    missed_deadlines: int

    @property
    def loop_hz(self) -> float:
        return self.ticks / self.wall_s if self.wall_s > 0 else 0.0

    @property
    def bus_hz(self) -> float:
        return self.bus_cycles / self.wall_s if self.wall_s > 0 else 0.0


def nominal_calibration(desc: DeviceDescription, ids: Sequence[int] = ACTUATOR_IDS
                        ) -> tuple[LegCalibration, ...]:
    """The datasheet map for every leg: count 0 at the short stroke end, 4095 at the long."""
    act = desc.actuator
    return tuple(LegCalibration.nominal(leg, i, act.min_length, act.max_length)
                 for leg, i in enumerate(ids))
