"""Control-cycle time on the MightyZap bus, computed from baud rate and packet sizes.

One cycle: a symmetric store of six goal positions (27 bytes), six present-
position Loads (9 + 9 bytes each) with 1 ms turnaround each, and the RFT
frame (19 bytes on its own 115200 bps UART, in parallel). See
`drivers.bus_timing`.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from drivers.bus_timing import cycle_timing  # noqa: E402


def bus_cycle_ms(baud: int) -> float:
    """Milliseconds per control cycle at `baud` on the actuator bus."""
    return cycle_timing(baud).cycle_s * 1e3


BENCHMARKS = {
    "bus_cycle_ms_57600": lambda: bus_cycle_ms(57600),
    "bus_cycle_ms_115200": lambda: bus_cycle_ms(115200),
}
