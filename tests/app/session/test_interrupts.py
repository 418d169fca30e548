"""SIGINT and SIGTERM during `run` (sim and emulated devices) and `reproduce`: the device is
closed (its processes end), the partial outputs load, metrics.json says where it stopped,
and the exit code is 130 or 143.

The signal goes to the command's process alone (a terminal's Ctrl-C reaches its whole
group) at a random moment after the run has started streaming its outputs.
"""

from __future__ import annotations

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from app.recording.timeseries import COLUMNS, read_timeseries
from app.recording.viser_file import MAX_FRAMES
from tests.conftest import wait_for

ROOT = Path(__file__).resolve().parents[3]
STARTUP_S = 180.0  # generous bounds for a loaded CI machine; a healthy run takes seconds
SCENARIO = """
name = "interrupted"
[device]
backend = "{backend}"
[operator]
type = "pilot"
[faults]
preset = "haptic"
[run]
duration = 120.0
stop_at_goal = false
record_viser = {viser}
"""


def children(pid: int) -> set[int]:
    """Every live descendant of `pid` (from /proc)."""
    parents: dict[int, int] = {}
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        parents[int(stat.parent.name)] = int(fields[1])
    found, frontier = set(), {pid}
    while frontier:
        frontier = {p for p, pp in parents.items() if pp in frontier} - found
        found |= frontier
    return found


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def start(argv: list[str], cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.Popen([sys.executable, "-m", "app.cli", *argv], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


# The emulated device's bus has reply deadlines of tens of ms: on a loaded machine its
# start-up check can fail, so those cases run in the `realtime` step.
EMULATED = pytest.mark.realtime


@pytest.mark.parametrize("backend,signum,viser", [
    ("sim", signal.SIGINT, "true"), ("sim", signal.SIGTERM, "false"),
    pytest.param("emulated", signal.SIGINT, "false", marks=EMULATED),
    pytest.param("emulated", signal.SIGTERM, "true", marks=EMULATED),
])
def test_a_signal_during_run_keeps_the_outputs(tmp_path, backend, signum, viser):
    (tmp_path / "s.toml").write_text(SCENARIO.format(backend=backend, viser=viser))
    out = tmp_path / "out"
    proc = start(["run", "s.toml", "--out", "out"], tmp_path)
    try:
        # The output streams exist once the handlers are in place and the run is starting.
        assert wait_for(lambda: (out / "timeseries.csv").exists() or proc.poll() is not None,
                        STARTUP_S), "the run never started"
        assert proc.poll() is None, proc.communicate()
        time.sleep(random.Random(f"{backend}{signum}").uniform(0.5, 2.0))
        kids = children(proc.pid)
        proc.send_signal(signum)
        try:
            _, err = proc.communicate(timeout=STARTUP_S)
        except subprocess.TimeoutExpired:
            proc.kill()
            pytest.fail(f"no exit {STARTUP_S} s after the signal: {proc.communicate()[1][-2000:]}")
    finally:
        proc.kill()
    assert proc.returncode == 128 + signum, err
    assert "Traceback" not in err
    assert f"interrupted by {signal.Signals(signum).name}" in err
    assert not [k for k in kids if alive(k)], "the device's processes outlived the run"

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["outcome"].startswith("interrupted at ")
    t_stop = float(metrics["outcome"].split()[2])
    assert 0 < t_stop < 120 and metrics["duration_s"] == pytest.approx(t_stop, abs=0.05)
    data = read_timeseries(out / "timeseries.csv")
    assert data.shape[1] == len(COLUMNS) and len(data) >= 1
    assert data[-1, 0] == pytest.approx(t_stop, abs=0.05)
    with np.load(out / "operator.npz") as rec:
        ticks = rec["hand_wrench"].shape[0]
        assert ticks == pytest.approx(t_stop / float(rec["period"]), abs=1.5)
    assert (out / "teleop.png").stat().st_size > 0 and (out / "path.png").stat().st_size > 0
    assert (out / "session.viser").exists() == (viser == "true")
    assert not list(out.glob(".*.tmp")), "temporary files left behind"


def test_a_signal_during_reproduce_keeps_a_metrics_file(tmp_path):
    proc = start(["reproduce", "table2", "--out", "rp", "--duration", "12",
                  "--skip-sensitivity"], tmp_path)
    try:
        assert wait_for(lambda: (tmp_path / "rp").exists() or proc.poll() is not None, STARTUP_S)
        time.sleep(1.5)
        proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=STARTUP_S)
    finally:
        proc.kill()
    assert proc.returncode == 143, err
    assert "Traceback" not in err
    doc = json.loads((tmp_path / "rp" / "metrics.json").read_text())
    assert doc["outcome"].startswith("interrupted at ") and doc["reproducing"] == "table2"


def test_frame_budget_holds_for_the_longest_run():
    from app.recording.viser_file import frame_ticks
    from sim.table import MAX_DURATION_S

    assert MAX_DURATION_S / (frame_ticks(MAX_DURATION_S, 0.001) * 0.001) <= MAX_FRAMES
    assert frame_ticks(60.0, 0.001) == 33
