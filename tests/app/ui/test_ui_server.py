"""The UI's command plumbing without a browser: dispatch, the snapshot channel, the engine
process, the control lock, widget and gizmo callbacks, recording, CLI input errors."""

from __future__ import annotations

import pickle
import time
import typing
from types import SimpleNamespace

import numpy as np
import pytest

from app.cli import main
from app.recording.timeseries import COLUMNS, timeseries_row
from app.session.commands import (
    ClearFaults,
    Command,
    EStop,
    InjectFaults,
    LoadScenario,
    Pause,
    Quit,
    ReleaseHand,
    Reset,
    SetController,
    SetFeedback,
    SetHandTarget,
    SetLegFault,
    SetWorld,
    Start,
    UseLiveHand,
)
from app.session.process import (
    EngineProcess,
    EngineSpec,
    dispatch,
    engine_from_spec,
)
from app.session.snapshot_channel import SnapshotChannel
from app.ui.control_lock import ControlLock
from app.ui.hand import HAND_GAIN, target_from_drag
from app.ui.panel import check_scenario_path, faulty_text
from tests.conftest import wait_for


@pytest.fixture(scope="module")
def engine():
    return engine_from_spec(EngineSpec())


def test_dispatch_applies_commands_by_type(engine):
    spec = EngineSpec()
    engine = dispatch(engine, Start(), spec)
    assert engine.state == "running"
    for command in (SetController("nftsmc", "simulation"), InjectFaults("haptic"),
                    SetLegFault(1, 0.4, 1.0), SetFeedback(False, 2.0),
                    SetHandTarget((0.01, 0.0))):
        assert dispatch(engine, pickle.loads(pickle.dumps(command)), spec) is engine  # queued
    for _ in range(20):
        engine.step()
    s = engine.snapshot()
    assert s.controller == "NFTSMC" and not s.feedback_enabled and engine.feedback_gain == 2.0
    assert s.faulty == (True, True, False, True, False, True) and s.rho[0] == 0.4
    assert s.hand_target is not None and s.hand_target[0] == pytest.approx(0.01)
    dispatch(engine, EStop("test"), spec)
    assert engine.state == "stopped" and engine.events[-1] == "test"
    other = dispatch(engine, SetWorld("open"), spec)
    assert other.world_spec.name == "open" and other.device is engine.device


def test_bad_commands_become_error_events_never_a_crash(engine):
    spec = EngineSpec()
    n = len(engine.events)
    assert dispatch(engine, {"cmd": "start"}, spec) is engine       # the old dict form
    assert dispatch(engine, "start", spec) is engine
    assert dispatch(engine, InjectFaults("nope"), spec) is engine
    assert dispatch(engine, SetController("no-such-controller"), spec) is engine
    assert dispatch(engine, LoadScenario("/no/such/scenario.toml"), spec) is engine
    errors = engine.events[n:]
    assert len(errors) == 5 and all(e.startswith("error: ") for e in errors)
    assert "unknown command {'cmd': 'start'}" in errors[0] and "app.session.commands" in errors[0]
    assert errors[1].startswith("error: str: unknown command 'start'")
    assert errors[2].startswith("error: InjectFaults: unknown fault preset 'nope'; known: ")
    assert errors[3].startswith("error: SetController: ")
    assert errors[4].startswith("error: LoadScenario: ")


def test_every_command_crosses_the_queue_and_is_applied(engine):
    """One of each member of the `Command` union, pickled as the queue does: none is
    refused (`Quit` stops `serve` before any dispatch)."""
    spec = EngineSpec()
    scenario = str(check_scenario_path("thesis-teleop").resolve())
    samples = [Start(), Pause(), Reset(), EStop(), SetController("proposed"),
               InjectFaults("haptic"), ClearFaults(), SetLegFault(2, 0.1, 0.0),
               SetFeedback(True), SetHandTarget((0.0, 0.0)), ReleaseHand(), UseLiveHand(),
               SetWorld("open"), LoadScenario(scenario)]
    assert {type(c) for c in samples} | {Quit} == set(typing.get_args(Command))
    for command in samples:
        n = len(engine.events)
        engine = dispatch(engine, pickle.loads(pickle.dumps(command)), spec)
        assert not [e for e in engine.events[n:] if e.startswith("error")], command
    assert engine.world_spec.name != "open"          # the scenario's world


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
        proc.send(Start())
        proc.send(SetHandTarget((0.012, 0.0)))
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

    def send(self, command: Command) -> None:
        self.sent.append(command)

    def latest(self):
        return None

    def shutdown(self):
        self.sent.append("shutdown")


@pytest.fixture(scope="module")
def ui(engine):
    from app.ui.app import UiApp

    fake = FakeEngine(engine_from_spec(EngineSpec()).snapshot())
    app = UiApp(fake, port=0)
    yield app
    app.close()


def _wait_sent(fake, kind, timeout=3.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        hits = [c for c in fake.sent if isinstance(c, kind)]
        if hits:
            return hits[-1]
        time.sleep(0.02)
    raise AssertionError(f"{kind.__name__} not sent: {fake.sent}")


def test_widgets_send_engine_commands(ui):
    fake = ui.engine
    ui.panel.fb_gain.value = 2.0        # programmatic changes fire on_update (client None)
    assert _wait_sent(fake, SetFeedback) == SetFeedback(True, 2.0)
    ui.panel.controller.value = "NFTSMC"
    assert _wait_sent(fake, SetController) == SetController("nftsmc", "simulation")
    ui.panel.rho.value = 0.3
    assert _wait_sent(fake, SetLegFault) == SetLegFault(1, 0.3, 0.0)
    ui.hand.push.value = True
    assert _wait_sent(fake, SetHandTarget) == SetHandTarget((0.008, 0.0))


def test_gizmo_events_from_the_controller_only(ui):
    fake, hand = ui.engine, ui.hand
    ui.lock.owner = 7
    fake.sent.clear()
    moved = SimpleNamespace(name=hand.gizmo.name, position=hand.rest + (0.04, 0.0, 0.0))
    hand._incoming_pose(8, moved)
    assert fake.sent == []                                  # not the controller: put back
    assert np.allclose(hand.gizmo.position, hand.rest)
    hand._incoming_pose(7, moved)
    assert isinstance(fake.sent[-1], SetHandTarget)
    assert fake.sent[-1].offset[0] == pytest.approx(0.04 * HAND_GAIN)
    hand._on_gizmo(SimpleNamespace(client_id=8, phase="end", target=moved))
    assert isinstance(fake.sent[-1], SetHandTarget)         # another's drag end: nothing
    hand._on_gizmo(SimpleNamespace(client_id=7, phase="end", target=moved))
    assert fake.sent[-1] == ReleaseHand()
    fake.sent.clear()
    ui.lock.disconnect(7)                                   # deadman
    assert fake.sent == [ReleaseHand()]


def test_frame_cost_and_status(ui):
    snap = ui.engine.current[0]
    ui.frame(snap, {"period_p99_ms": 1.2})
    assert "**Status:** ready" in ui.panel.status.content
    assert "period p99 1.20 ms" in ui.panel.status.content
    assert faulty_text(snap) == "**Faulty legs:** none"
    assert ui.frame_ms < 50


def test_recorder_rows_match_columns(ui):
    snap = ui.engine.current[0]
    assert len(timeseries_row(snap)) == len(COLUMNS)
    ui.recorder.start()
    ui.frame(snap, {})
    ui.recorder.stop()
    lines = ui.recorder.csv_text().splitlines()
    assert ui.recorder.viser_bytes and lines[0] == ",".join(COLUMNS) and len(lines) == 2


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


def test_run_scenario_refuses_a_bad_file_in_the_ui_process(ui, tmp_path):
    """An empty replay recording would kill the engine: nothing is sent."""
    (tmp_path / "operator.npz").write_bytes(b"")
    (tmp_path / "s.toml").write_text(f'name = "x"\n[operator]\ntype = "replay"\n'
                                     f'session = "{tmp_path / "operator.npz"}"\n')
    fake = ui.engine
    ui.panel.scenario_path.value = str(tmp_path / "s.toml")   # from Python: accepted
    fake.sent.clear()
    ui.panel._run_scenario(SimpleNamespace(client_id=None, client=None))
    assert fake.sent == []
    ui.panel.scenario_path.value = "thesis-teleop"
    ui.panel._run_scenario(SimpleNamespace(client_id=None, client=None))
    assert fake.sent == [LoadScenario(str(check_scenario_path("thesis-teleop").resolve())),
                         Start()]


def _get(url: str) -> int:
    import urllib.request

    with urllib.request.urlopen(url, timeout=10) as r:
        return r.status


def test_killing_the_engine_under_the_ui_then_restarting_it():
    import os
    import signal

    from app.ui.app import UiApp

    app = UiApp(EngineProcess(EngineSpec()), port=0)
    try:
        pid = app.engine.process.pid
        os.kill(pid, signal.SIGKILL)
        end = time.monotonic() + 5
        while app.engine_down is None and time.monotonic() < end:
            time.sleep(0.02)
        assert app.engine_down == "died: killed by SIGKILL"
        assert wait_for(lambda: "engine process died: killed by SIGKILL"
                         in app.panel.status.content)
        assert app.panel.restart.visible
        assert _get(f"http://127.0.0.1:{app.port}/") == 200        # still serving
        app.panel.fb_gain.value = 0.5                              # the UI still takes input
        app.panel._restart(SimpleNamespace(client_id=None, client=None))
        assert app.engine.alive and app.engine.process.pid != pid
        assert app.engine_down is None and app.engine.deaths == ["killed by SIGKILL"]
        app.send(Start())
        assert wait_for(lambda: app.engine.current[0].state == "running")
        assert wait_for(lambda: "**Status:** running" in app.panel.status.content)
        assert not app.panel.restart.visible
        assert app.engine.current[0].feedback_enabled     # the widgets' settings, resent
    finally:
        app.close()


def _engine_child(ui_pid: int) -> int:
    """The UI process's engine child (not multiprocessing's resource tracker)."""
    from pathlib import Path

    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            ppid = int(stat.read_text().rsplit(")", 1)[1].split()[1])
            cmd = (stat.parent / "cmdline").read_bytes()
        except (OSError, ValueError, IndexError):
            continue
        if ppid == ui_pid and b"spawn_main" in cmd and b"resource_tracker" not in cmd:
            return int(stat.parent.name)
    raise AssertionError("no engine process under the UI")


class _Lines:
    """A pipe's lines as they come, read by a thread (a hung child never hangs the test)."""

    def __init__(self, stream) -> None:
        import queue
        import threading

        self.queue, self.seen = queue.Queue(), []
        threading.Thread(target=lambda: [self.queue.put(x) for x in stream], daemon=True).start()

    def expect(self, text: str, timeout: float = 120.0) -> str:   # 2 shared cores
        import queue

        end = time.monotonic() + timeout
        while (left := end - time.monotonic()) > 0:
            try:
                line = self.queue.get(timeout=left)
            except queue.Empty:
                break
            self.seen.append(line)
            if text in line:
                return line
        raise AssertionError(f"{text!r} not in {self.seen}")

    def rest(self, timeout: float = 5.0) -> str:
        import contextlib
        import queue

        with contextlib.suppress(queue.Empty):
            while True:
                self.seen.append(self.queue.get(timeout=timeout))
        return "".join(self.seen)


def test_ui_command_survives_an_engine_death_and_never_exits_0():
    import os
    import signal
    import subprocess
    import sys

    ui = subprocess.Popen([sys.executable, "-m", "app.cli", "ui", "--port", "0",
                           "--no-browser"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                          text=True)
    out, err = _Lines(ui.stdout), _Lines(ui.stderr)
    try:
        url = out.expect("UI at http://127.0.0.1:").split("UI at ")[1].split()[0]
        assert not url.endswith(":0/")                     # the port actually used
        os.kill(_engine_child(ui.pid), signal.SIGKILL)
        err.expect("engine process died (killed by SIGKILL)")
        assert _get(url) == 200 and ui.poll() is None       # still serving
        ui.send_signal(signal.SIGTERM)
        code = ui.wait(30)
    finally:
        if ui.poll() is None:   # a failed check: let it shut its engine down first
            ui.terminate()
            try:
                ui.wait(30)
            except subprocess.TimeoutExpired:
                ui.kill()
                ui.wait()
    rest = err.rest(1.0)
    assert code == 1
    assert "the engine process died 1 time(s)" in rest and "Traceback" not in rest


def test_ui_on_a_busy_port_fails_with_one_line(capsys):
    import socket

    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        assert main(["ui", "--port", str(port), "--no-browser"]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (f"haptic-teleop: error: --port {port}: already in use on 127.0.0.1 "
                   "(another program serves there; choose another --port, or --port 0 "
                   "for any free port)")


def _playback_dirs() -> set:
    import tempfile
    from pathlib import Path

    return set(Path(tempfile.gettempdir()).glob("haptic-teleop-playback-*"))


@pytest.mark.parametrize("port", ["busy", "70000", "-1"])
def test_playback_bad_or_busy_port_is_one_line_and_leaves_nothing(port, tmp_path, capsys):
    import socket

    (tmp_path / "session.viser").write_bytes(b"recording")
    before = _playback_dirs()
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        p = str(busy.getsockname()[1]) if port == "busy" else port
        assert main(["playback", str(tmp_path), "--port", p]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"haptic-teleop: error: --port {p}: ") and err.count("\n") == 1
    assert ("already in use" in err) == (port == "busy")
    assert _playback_dirs() == before and sorted(tmp_path.iterdir()) == [
        tmp_path / "session.viser"]


def test_playback_serves_the_client_and_the_recording_in_place(tmp_path):
    import threading
    import urllib.error
    import urllib.request
    from importlib import resources
    from pathlib import Path

    from app.session.playback import make_server

    rec = tmp_path / "session.viser"
    rec.write_bytes(b"\x00recording")
    with resources.as_file(resources.files("viser") / "client" / "build" / "index.html") as page:
        before = _playback_dirs()
        with make_server(rec, Path(page), 0) as httpd:
            threading.Thread(target=httpd.serve_forever, daemon=True).start()
            base = f"http://127.0.0.1:{httpd.server_address[1]}"
            with urllib.request.urlopen(f"{base}/index.html?playbackPath=session.viser") as r:
                assert r.read() == Path(page).read_bytes()
            with urllib.request.urlopen(f"{base}/session.viser") as r:
                assert r.read() == rec.read_bytes()
            with pytest.raises(urllib.error.HTTPError, match="404"):
                urllib.request.urlopen(f"{base}/../etc/passwd")
            httpd.shutdown()
        assert _playback_dirs() == before
