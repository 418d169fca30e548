"""Haptic-loop figures: the tick against a MuJoCo step, a headless run, 5 kHz, the compiler.

- mj_step_us: `mj_step` alone on the device model, on a copy of the loop's data (so the
  loop's state is not disturbed).
- haptic_tick_us: one full tick (sensor reads, FK, admittance, ESO2 + Proposed FTC,
  faults, the hand, the plant step), after 10.5 s of Table 9's run (into the faults).
- tick_over_mj_step: haptic_tick_us / mj_step_us, both measured in the same call,
  interleaved in rounds (the machine is shared: a ratio is what carries over).
- haptic_60s_wall_s: wall time of a headless 60 s haptic run.
- rtf_5khz: real-time factor of a 20 s haptic run at 0.2 ms period (5 kHz).
- table2_wall_s: `reproduce table2`'s runs of the five thesis controllers (20 s each);
  table2_wall_s_before: the same from the pure-Python tick, from its recorded cost in
  MuJoCo steps (TICK_BEFORE_IN_MJ_STEPS) times this run's mj_step_us.
- jit_cold_s / jit_warm_s: the first loop's build and tick in a new process, with an
  empty numba cache (compiles everything) and again (loads it from disk).
"""

from __future__ import annotations

import functools
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import mujoco

from app.control.faults import FAULT_PRESETS
from app.devices.description import DeviceDescription
from app.devices.simulated import SimulatedDevice
from app.haptics.build import HapticConfig, build_loop
from app.haptics.loop import HapticLoop
from app.haptics.operators import VirtualHand
from app.reproduce.table9 import Table9Settings, operator
from bench.timing import median_us

ROOT = Path(__file__).resolve().parents[1]
# The pure-Python tick of `run_tracking` (commit a20570e) cost this many mj_steps of the
# same machine: 109-128 us against 12.4-12.8 us (median of 5 runs of 1 s, each beside 1000
# mj_steps on a copy of its data), measured on 2026-12-15 before the change.
TICK_BEFORE_IN_MJ_STEPS = 8.6
TABLE2_CONTROLLERS = 5
TABLE2_SECONDS = 20.0


def _loop(period: float = 0.001) -> HapticLoop:
    desc = DeviceDescription.default()
    loop = build_loop(SimulatedDevice(desc, period=period), desc,
                      HapticConfig(controller="proposed", faults=FAULT_PRESETS["haptic"]),
                      operator=operator(Table9Settings()))
    loop.reset()
    return loop


@functools.cache
def _tick_and_step() -> tuple[float, float]:
    """(tick [us], mj_step [us]) medians, interleaved in rounds of 500 calls each."""
    loop = _loop()
    for _ in range(10500):  # into the faults
        loop.tick()
    device = loop.device
    assert isinstance(device, SimulatedDevice)  # _loop builds one: its MuJoCo plant is timed
    plant = device.plant
    copy = mujoco.MjData(plant.model)
    mujoco.mj_copyData(copy, plant.model, plant.data)
    ticks, steps = [], []
    for _ in range(8):
        ticks.append(median_us(loop.tick, repeat=500, warmup=0))
        steps.append(median_us(lambda: mujoco.mj_step(plant.model, copy), repeat=500,
                               warmup=0))
    return statistics.median(ticks), statistics.median(steps)


def haptic_tick_us() -> float:
    return _tick_and_step()[0]


def mj_step_us() -> float:
    return _tick_and_step()[1]


def tick_over_mj_step() -> float:
    tick, step = _tick_and_step()
    return tick / step


def haptic_60s_wall_s() -> float:
    """Wall time of a headless 60 s haptic run (random operator, faults from 10 s)."""
    loop = _loop()
    assert isinstance(loop.operator, VirtualHand)
    start = time.perf_counter()
    loop.run(60.0)
    return time.perf_counter() - start


def rtf_5khz() -> float:
    """Real-time factor of a 20 s haptic run at a 0.2 ms period."""
    loop = _loop(period=0.0002)
    start = time.perf_counter()
    loop.run(20.0)
    return 20.0 / (time.perf_counter() - start)


def table2_wall_s() -> float:
    """Wall time of the five thesis controllers' Table 2 runs (20 s each, bare plant)."""
    from app.control.controllers import CONTROLLERS
    from app.reproduce.tables import TableSettings, run_table_controller

    start = time.perf_counter()
    for name in CONTROLLERS:
        run_table_controller(name, TableSettings(duration=TABLE2_SECONDS))
    return time.perf_counter() - start


def table2_wall_s_before() -> float:
    """The same runs' wall time with the pure-Python tick, from its recorded cost."""
    ticks = TABLE2_CONTROLLERS * TABLE2_SECONDS / 0.001
    return ticks * TICK_BEFORE_IN_MJ_STEPS * mj_step_us() * 1e-6


_JIT_PROBE = """
import sys, time
t0 = time.perf_counter()
from app.devices.description import DeviceDescription
from app.devices.simulated import SimulatedDevice
from app.haptics.build import HapticConfig, build_loop
desc = DeviceDescription.default()
t1 = time.perf_counter()
loop = build_loop(SimulatedDevice(desc), desc, HapticConfig(nominal="rigid-top"))
loop.reset()
loop.tick()
print(time.perf_counter() - t1)
"""


@functools.cache
def _jit_times() -> tuple[float, float]:
    with tempfile.TemporaryDirectory(prefix="bench-numba-") as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache, "PYTHONPATH": str(ROOT)}
        times = []
        for _ in range(2):
            out = subprocess.run([sys.executable, "-c", _JIT_PROBE], cwd=ROOT, env=env,
                                 check=True, capture_output=True, text=True).stdout
            times.append(float(out.split()[-1]))
    return times[0], times[1]


def jit_cold_s() -> float:
    return _jit_times()[0]


def jit_warm_s() -> float:
    return _jit_times()[1]


BENCHMARKS = {"mj_step_us": mj_step_us, "haptic_tick_us": haptic_tick_us,
              "tick_over_mj_step": tick_over_mj_step, "haptic_60s_wall_s": haptic_60s_wall_s,
              "rtf_5khz": rtf_5khz, "table2_wall_s": table2_wall_s,
              "table2_wall_s_before": table2_wall_s_before, "jit_cold_s": jit_cold_s,
              "jit_warm_s": jit_warm_s}
