"""Haptic-loop figures: one full tick, and a headless 60 s run."""

from __future__ import annotations

import time

from timing import median_us  # bench/ is on sys.path (run.py)

from app.control.faults import PRESETS as FAULTS
from app.device_file import DeviceDescription
from app.devices.simulated import SimulatedDevice
from app.haptics.operators import VirtualHand
from app.haptics.stack import HapticConfig, build_loop
from app.haptics.table9 import Table9Settings, operator


def _loop():
    desc = DeviceDescription.default()
    loop = build_loop(SimulatedDevice(desc), desc,
                      HapticConfig(controller="proposed", faults=FAULTS["haptic"]),
                      operator=operator(Table9Settings()))
    loop.reset()
    return loop


def haptic_tick_us() -> float:
    """Sensor reads, FK, admittance, ESO2 + Proposed FTC, faults, plant step (with a hand)."""
    loop = _loop()
    for _ in range(10500):  # into the faults
        loop.tick()
    return median_us(loop.tick, repeat=3000, warmup=0)


def haptic_60s_wall_s() -> float:
    """Wall time of a headless 60 s haptic run (random operator, faults from 10 s)."""
    loop = _loop()
    assert isinstance(loop.operator, VirtualHand)
    start = time.perf_counter()
    loop.run(60.0)
    return time.perf_counter() - start


BENCHMARKS = {"haptic_tick_us": haptic_tick_us, "haptic_60s_wall_s": haptic_60s_wall_s}
