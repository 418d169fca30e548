"""The UI's command plumbing without a browser: dispatch, the snapshot channel, the engine
process, the control lock, widget and gizmo callbacks, recording, CLI input errors."""

from __future__ import annotations

import time
from types import SimpleNamespace

import numpy as np
import pytest

from app.cli import main
from app.session.process import EngineProcess, EngineSpec, SnapshotChannel, build_engine, dispatch
from app.ui.control import ControlLock
from app.ui.hand import HAND_GAIN, target_from_drag
from app.ui.panel import check_scenario_path, faulty_text
from app.ui.record import COLUMNS, csv_row


@pytest.fixture(scope="module")
def engine():
    return build_engine(EngineSpec())


def test_dispatch_maps_commands_to_engine_methods(engine):
    spec = EngineSpec()
    engine = dispatch(engine, {"cmd": "start"}, spec)
    assert engine.state == "running"
    dispatch(engine, {"cmd": "set_controller", "name": "nftsmc", "preset": "simulation"}, spec)
    dispatch(engine, {"cmd": "inject_faults", "preset": "haptic"}, spec)
    dispatch(engine, {"cmd": "set_leg_fault", "leg": 1, "rho": 0.4, "bias": 1.0}, spec)
    dispatch(engine, {"cmd": "set_feedback", "enabled": False, "gain": 2.0}, spec)
    dispatch(engine, {"cmd": "set_hand_target", "offset": [0.01, 0.0]}, spec)
    for _ in range(20):
        engine.step()
    s = engine.snapshot()
    assert s.controller == "NFTSMC" and not s.feedback_enabled
    assert s.faulty == (True, True, False, True, False, True)
    assert s.hand_target is not None and s.hand_target[0] == pytest.approx(0.01)
    dispatch(engine, {"cmd": "estop", "reason": "test"}, spec)
    assert engine.state == "stopped"
    dispatch(engine, {"cmd": "nonsense"}, spec)
    dispatch(engine, {"cmd": "inject_faults", "preset": "nope"}, spec)
    assert engine.events[-2].startswith("error: nonsense")
    assert engine.events[-1].startswith("error: inject_faults")
    other = dispatch(engine, {"cmd": "set_world", "name": "open"}, spec)
    assert other.world_spec.name == "open" and other.device is engine.device


def test_snapshot_channel_is_latest_wins():
    writer = SnapshotChannel()
    reader = SnapshotChannel(writer.name)
    try:
        assert reader.read() is None
        writer.write({"n": 1})
        writer.write({"n": 2, "a": np.arange(1000.0)})
        got = reader.read()
        assert got["n"] == 2 and got["a"][-1] == 999.0
        assert reader.read() is None      # nothing new
    finally:
        reader.close()
        writer.close()


def test_engine_process_runs_paced_and_shuts_down_safely():
    proc = EngineProcess(EngineSpec())
    try:
        proc.send("start")
        proc.send("set_hand_target", offset=(0.012, 0.0))
        time.sleep(1.5)
        proc.latest()
        snap, timing = proc.current
        assert snap.state == "running" and 0.8 < snap.t < 2.0   # paced near real time
        assert snap.loop_rate_hz > 500 and snap.tick_p50_ms > 0
        assert snap.robot_pose[0] > 0.65                      # the live hand drives it
        assert {"period_p99_ms", "overruns"} <= set(timing)
    finally:
        proc.shutdown()
    assert not proc.alive


def test_control_lock_one_controller_and_deadman():
    released = []
    lock = ControlLock(on_release=lambda: released.append(1))
    lock.connect(1)
    lock.connect(2)
    assert lock.owner == 1 and lock.allowed(1) and not lock.allowed(2)
    lock.disconnect(2)
    assert not released                      # a viewer leaving changes nothing
    lock.take(2)
    assert lock.owner == 2 and released == [1]
    lock.disconnect(2)
    assert lock.owner is None and released == [1, 1]   # deadman: the hand lets go


def test_gizmo_drag_maps_to_a_clamped_hand_target():
    assert target_from_drag((0.04, -0.02, 0.3)) == pytest.approx((0.04 * HAND_GAIN,
                                                                   -0.02 * HAND_GAIN))
    assert target_from_drag((1.0, 0.0)) == pytest.approx((0.03, 0.0))


class FakeEngine:
    """Records commands; serves one snapshot."""

    def __init__(self, snap) -> None:
        self.current = (snap, {"period_p99_ms": 1.0})
        self.spec = EngineSpec()
        self.alive = True
        self.deaths: list = []
        self.sent: list = []

    def send(self, cmd, **args):
        self.sent.append((cmd, args))

    def latest(self):
        return None

    def shutdown(self):
        self.sent.append(("shutdown", {}))


@pytest.fixture(scope="module")
def ui(engine):
    from app.ui.app import UiApp

    fake = FakeEngine(build_engine(EngineSpec()).snapshot())
    app = UiApp(fake, port=0)
    yield app
    app.close()


def _wait_sent(fake, cmd, timeout=3.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        hits = [a for c, a in fake.sent if c == cmd]
        if hits:
            return hits[-1]
        time.sleep(0.02)
    raise AssertionError(f"{cmd} not sent: {fake.sent}")


def test_widgets_send_engine_commands(ui):
    fake = ui.engine
    ui.panel.fb_gain.value = 2.0        # programmatic changes fire on_update (client None)
    assert _wait_sent(fake, "set_feedback") == {"enabled": True, "gain": 2.0}
    ui.panel.controller.value = "NFTSMC"
    assert _wait_sent(fake, "set_controller") == {"name": "nftsmc", "preset": "simulation"}
    ui.panel.rho.value = 0.3
    assert _wait_sent(fake, "set_leg_fault") == {"leg": 1, "rho": 0.3, "bias": 0.0}
    ui.hand.push.value = True
    assert _wait_sent(fake, "set_hand_target") == {"offset": (0.008, 0.0)}


def test_gizmo_events_from_the_controller_only(ui):
    fake, hand = ui.engine, ui.hand
    ui.lock.owner = 7
    fake.sent.clear()
    moved = SimpleNamespace(name=hand.gizmo.name, position=hand.rest + (0.04, 0.0, 0.0))
    hand._incoming_pose(8, moved)
    assert fake.sent == []                                  # not the controller: put back
    assert np.allclose(hand.gizmo.position, hand.rest)
    hand._incoming_pose(7, moved)
    assert fake.sent[-1][0] == "set_hand_target"
    assert fake.sent[-1][1]["offset"][0] == pytest.approx(0.04 * HAND_GAIN)
    hand._on_gizmo(SimpleNamespace(client_id=8, phase="end", target=moved))
    assert fake.sent[-1][0] == "set_hand_target"            # another's drag end: nothing
    hand._on_gizmo(SimpleNamespace(client_id=7, phase="end", target=moved))
    assert fake.sent[-1] == ("release_hand", {})
    ui.lock.disconnect(7)                                   # deadman
    assert fake.sent[-1] == ("release_hand", {})


def test_frame_cost_and_status(ui):
    snap = ui.engine.current[0]
    ui.frame(snap, {"period_p99_ms": 1.2})
    assert "**Status:** ready" in ui.panel.status.content
    assert "period p99 1.20 ms" in ui.panel.status.content
    assert faulty_text(snap) == "**Faulty legs:** none"
    assert ui.frame_ms < 50


def test_recorder_rows_match_columns(ui):
    snap = ui.engine.current[0]
    assert len(csv_row(snap)) == len(COLUMNS)
    ui.recorder.start()
    ui.frame(snap, {})
    ui.recorder.stop()
    assert ui.recorder.viser_bytes and ui.recorder.csv_text().startswith("t_s,state")


def test_bad_scenario_path_is_an_input_error(tmp_path):
    from app.errors import InputError

    with pytest.raises(InputError, match="no such file"):
        check_scenario_path(str(tmp_path / "missing.toml"))


@pytest.mark.parametrize("argv", [["ui", "--port", "70000", "--no-browser"],
                                  ["ui", "--host", "not-an-ip", "--no-browser"],
                                  ["ui", "--scenario", "/no/such.toml", "--no-browser"]])
def test_cli_bad_input_exits_2(argv, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("haptic-teleop: error:") and len(err.strip().splitlines()) == 1
