"""The engine process: its scheduling priority, its death (kill -9 or an exception in a
tick) told to the UI process, its restart, and the UI-side check of a scenario file."""

from __future__ import annotations

import os
import resource
import signal
import subprocess
import sys
import textwrap
from multiprocessing import Event, Queue

import numpy as np
import pytest

from app.errors import InputError
from app.session.commands import Start
from app.session.priority import FIFO_PRIORITY, NICE, scheduling_policy
from app.session.process import EngineProcess, EngineSpec
from app.session.scenario_check import check_scenario
from app.session.snapshot_channel import SnapshotChannel
from tests.conftest import wait_for


def _may_run_realtime() -> bool:
    return os.geteuid() == 0 or resource.getrlimit(resource.RLIMIT_RTPRIO)[0] >= FIFO_PRIORITY


@pytest.fixture(scope="module")
def proc():
    p = EngineProcess(EngineSpec())
    yield p
    p.shutdown()


def test_engine_process_reports_its_scheduling_policy(proc):
    assert wait_for(lambda: proc.latest() is not None)
    reported = proc.current[1]["scheduling"]
    assert reported == scheduling_policy(proc.process.pid)   # what the kernel says
    if _may_run_realtime():
        assert reported == f"SCHED_FIFO {FIFO_PRIORITY}"
    assert os.sched_getscheduler(0) == os.SCHED_OTHER       # only the engine, not us


FALLBACK = """
import os
{patch}
from app.session.priority import raise_priority
print(raise_priority())
"""
DENY_FIFO = ("def deny(*a):\n    raise PermissionError(1, 'Operation not permitted')\n"
             "os.sched_setscheduler = deny\n")
DENY_NICE = "os.nice = deny\n"


@pytest.mark.parametrize("patch, expected", [
    ("", f"SCHED_FIFO {FIFO_PRIORITY}"),
    (DENY_FIFO, f"nice {NICE}"),
    (DENY_FIFO + DENY_NICE, "normal"),
])
def test_priority_falls_back_from_fifo_to_nice_to_nothing(patch, expected):
    if not patch and not _may_run_realtime():
        pytest.skip("this user may not run SCHED_FIFO (no rtprio limit)")
    if patch == DENY_FIFO and os.geteuid() != 0:
        pytest.skip("nice -10 needs root or CAP_SYS_NICE")
    code = FALLBACK.format(patch=textwrap.dedent(patch))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=30, check=True).stdout
    assert out.strip() == expected


def test_killed_engine_is_reported_and_restarts():
    p = EngineProcess(EngineSpec())
    try:
        assert p.death is None
        os.kill(p.process.pid, signal.SIGKILL)
        assert wait_for(lambda: not p.alive)
        assert p.note_death() == "killed by SIGKILL"
        assert p.note_death() == "killed by SIGKILL" and len(p.deaths) == 1   # counted once
        p.send(Start())                               # to a dead engine: dropped, no error
        p.restart()
        assert p.alive and p.death is None
        p.send(Start())
        assert wait_for(lambda: p.latest() is not None and p.current[0].state == "running")
    finally:
        p.shutdown()
    assert p.death is None and p.deaths == ["killed by SIGKILL"]   # a shutdown is no death


def test_an_exception_in_a_tick_is_the_engines_last_word(monkeypatch):
    """`serve` itself, in this process: the tick raises; the UI process learns why, and the
    exception still ends the process (a non-zero exit, never a quiet 0)."""
    from app.session import priority, process
    from app.session.engine import SessionEngine

    monkeypatch.setattr(priority, "raise_priority", lambda: "normal")   # not this process
    calls = {"n": 0}
    real_step = SessionEngine.step

    def step(self):
        calls["n"] += 1
        if calls["n"] == 50:
            raise ZeroDivisionError("float division by zero")
        real_step(self)

    monkeypatch.setattr(SessionEngine, "step", step)
    channel = SnapshotChannel()
    stop, ready = Event(), Event()
    handler = signal.getsignal(signal.SIGINT)
    try:
        with pytest.raises(ZeroDivisionError):
            process.serve(EngineSpec(), Queue(), channel.name, stop, ready)
        assert channel.read() == ("died", "ZeroDivisionError: float division by zero")
    finally:
        signal.signal(signal.SIGINT, handler)
        channel.close()


def _scenario(tmp_path, operator_npz) -> str:
    (tmp_path / "s.toml").write_text(textwrap.dedent(f"""
        name = "replay-bad"
        [world]
        name = "open"
        [operator]
        type = "replay"
        session = "{operator_npz}"
        [run]
        duration = 5.0
        """))
    return str(tmp_path / "s.toml")


@pytest.mark.parametrize("make", [
    lambda f: f.write_bytes(b""),                                             # empty file
    lambda f: np.savez(f, hand_wrench=np.zeros((10, 6)), period=np.array(0.0)),
    lambda f: np.savez(f, hand_wrench=np.zeros((0, 6)), period=np.array(1e-3)),
    lambda f: f.write_bytes(b"PK\x03\x04 truncated"),
])
def test_a_scenario_that_would_kill_the_engine_is_refused_in_the_ui_process(tmp_path, make):
    npz = tmp_path / "operator.npz"
    make(npz)
    with pytest.raises(InputError, match="operator"):
        check_scenario(_scenario(tmp_path, npz))


def test_a_good_scenario_passes_the_ui_check(tmp_path):
    npz = tmp_path / "operator.npz"
    np.savez(npz, hand_wrench=np.zeros((10, 6)), period=np.array(1e-3))
    assert check_scenario(_scenario(tmp_path, npz)).operator.type == "replay"
    assert check_scenario("thesis-teleop").operator.type == "pilot"


ORPHAN = """
import time
from app.session.process import EngineProcess, EngineSpec
engine = EngineProcess(EngineSpec())
print(engine.process.pid, flush=True)
time.sleep(120)
"""


def _gone(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in ("Z", "X")   # exited (unreaped)
    except FileNotFoundError:
        return True


def test_an_engine_whose_ui_is_killed_stops_by_itself():
    """kill -9 of the UI process: its engine must not tick on (real-time) for nobody."""
    ui = subprocess.Popen([sys.executable, "-c", ORPHAN], stdout=subprocess.PIPE, text=True)
    try:
        pid = int(ui.stdout.readline())
        assert not _gone(pid)
        ui.kill()
        ui.wait()
        assert wait_for(lambda: _gone(pid), 10.0)
    finally:
        if ui.poll() is None:
            ui.kill()
            ui.wait()
