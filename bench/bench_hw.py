"""The haptic loop against the emulators: the real driver stack and hardware backend,
`HapticLoop` from `build_loop` in this process, the MuJoCo plant behind the pty
emulators in their own (2 cores shared). Figures: control ticks per wall second (1000 is
the target, `step` never runs faster) and bus cycles per wall second (the
computed maximum at 57600 bps is ~9.6 Hz with goal currents and the manual's gaps,
~29.3 Hz back to back).
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from app.devices.description import DeviceDescription  # noqa: E402
from app.devices.emulated import EmulatedHardwareDevice  # noqa: E402
from app.haptics.build import HapticConfig, build_loop  # noqa: E402

RUN_S = 3.0
_cache: dict[str, float] = {}


def _run() -> dict[str, float]:
    """One run (cached: both figures come from the same seconds of wall time)."""
    if not _cache:
        desc = DeviceDescription.default()
        device = EmulatedHardwareDevice(desc)
        try:
            loop = build_loop(device, desc, HapticConfig())
            loop.reset()
            cycles0, t0 = device.stats().bus_cycles, time.perf_counter()
            ticks = 0
            while time.perf_counter() - t0 < RUN_S:
                loop.tick()
                ticks += 1
            wall = time.perf_counter() - t0
            stats = device.stats()
            _cache.update(hw_loop_hz_emulated=ticks / wall,
                          hw_bus_hz_emulated=(stats.bus_cycles - cycles0) / wall,
                          hw_bus_hz_computed=device.bus_rate_hz)
        finally:
            device.close()
    return _cache


BENCHMARKS = {
    "hw_loop_hz_emulated": lambda: _run()["hw_loop_hz_emulated"],
    "hw_bus_hz_emulated": lambda: _run()["hw_bus_hz_emulated"],
}
