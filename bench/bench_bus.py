"""Control-cycle time on the MightyZap bus, computed from baud rate and packet sizes.

One cycle: a symmetric store of six goal positions (27 bytes), six present-
position Loads (9 + 9 bytes each) with 1 ms turnaround each, and the RFT
frame (19 bytes on its own 115200 bps UART, in parallel); with the manual's
gaps (5 ms after the store, 10 ms after each reply, the default profile) and
back to back. The hardware backend's cycle (`hw_cycle_ms_*`) adds the store
of the six goal currents. See `drivers.bus_timing`.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from drivers.bus_timing import (  # noqa: E402
    BACK_TO_BACK,
    MANUAL_PROFILE,
    BusProfile,
    CycleSpec,
    cycle_timing,
)


def bus_cycle_ms(baud: int, profile: BusProfile = MANUAL_PROFILE,
                 goal_current: bool = False) -> float:
    """Milliseconds per control cycle at `baud` on the actuator bus."""
    spec = CycleSpec(write_goal_current=goal_current, profile=profile)
    return cycle_timing(baud, spec=spec).cycle_s * 1e3


BENCHMARKS = {
    "bus_cycle_ms_57600": lambda: bus_cycle_ms(57600),
    "bus_cycle_ms_115200": lambda: bus_cycle_ms(115200),
    "bus_cycle_ms_57600_back_to_back": lambda: bus_cycle_ms(57600, BACK_TO_BACK),
    "hw_cycle_ms_57600": lambda: bus_cycle_ms(57600, goal_current=True),
    "hw_cycle_ms_57600_back_to_back": lambda: bus_cycle_ms(57600, BACK_TO_BACK, True),
}
