"""Session figures: the thesis teleoperation headless, memory in a run's length, profile lookups.

- mission_rtf: real-time factor of the thesis teleoperation run headless to the goal.
- run_peak_rss_mb_60s / _600s: peak resident memory [MB] of `haptic-teleop run` (all
  outputs, .viser included) for 60 s and 600 s of the thesis course, each in a fresh
  process; run_peak_rss_ratio_600s_60s is their ratio from the same bench run (flat
  memory: within 1.2).
- profile_tick_us_1k_rows / _100k_rows: cost of one tick's hand wrench [us] from a CSV
  force profile of that many rows (O(1) amortized lookups: the same for both).
"""

from __future__ import annotations

import functools
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from app.session.headless import run_scenario
from app.session.scenario import load_scenario, with_overrides

ROOT = Path(__file__).resolve().parents[1]
MEMORY_SCENARIO = """
name = "memory"
[operator]
type = "pilot"
[faults]
preset = "haptic"
[run]
duration = {duration}
stop_at_goal = false
"""


def mission_rtf() -> float:
    """Real-time factor of the thesis teleoperation scenario run headless to the goal."""
    scenario = with_overrides(load_scenario("thesis-teleop"), record_viser=False)
    return run_scenario(scenario).metrics["realtime_factor"]


@functools.cache
def peak_rss_mb(duration_s: float) -> float:
    """Peak RSS [MB] of a `run` of `duration_s` with every output, in its own process."""
    with tempfile.TemporaryDirectory(prefix="bench-rss-") as tmp:
        scenario = Path(tmp) / "memory.toml"
        scenario.write_text(MEMORY_SCENARIO.format(duration=duration_s))
        proc = subprocess.Popen([sys.executable, "-m", "app.cli", "run", str(scenario), "--out",
                                 str(Path(tmp) / "out")], cwd=ROOT,
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        _, status, usage = os.wait4(proc.pid, 0)
        proc.returncode = os.waitstatus_to_exitcode(status)
        if proc.returncode != 0:
            raise RuntimeError(f"run of {duration_s} s failed with exit {proc.returncode}")
        return usage.ru_maxrss / 1024  # kB on Linux


def profile_tick_us(rows: int, ticks: int = 20_000) -> float:
    """Microseconds per tick of a CSV force profile with `rows` rows (1 kHz ticks)."""
    from app.haptics.operators import ForceProfile
    from app.haptics.signals import read_csv_channels

    with tempfile.TemporaryDirectory() as tmp:
        t = np.arange(rows) * 0.001
        path = Path(tmp) / "profile.csv"
        np.savetxt(path, np.column_stack([t, np.sin(t), np.cos(t)]), delimiter=",",
                   header="t,fx,fy", comments="", fmt="%.6f")
        profile = ForceProfile(read_csv_channels(path))
    zero = np.zeros(6)
    start = time.perf_counter()
    for k in range(ticks):
        profile.hand_wrench(k * 0.001 * rows / ticks, zero, zero)  # the whole table
    return (time.perf_counter() - start) / ticks * 1e6


BENCHMARKS = {
    "mission_rtf": mission_rtf,
    "run_peak_rss_mb_60s": lambda: peak_rss_mb(60.0),
    "run_peak_rss_mb_600s": lambda: peak_rss_mb(600.0),
    "run_peak_rss_ratio_600s_60s": lambda: peak_rss_mb(600.0) / peak_rss_mb(60.0),
    "profile_tick_us_1k_rows": lambda: profile_tick_us(1_000),
    "profile_tick_us_100k_rows": lambda: profile_tick_us(100_000),
}
