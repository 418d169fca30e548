"""The session engine's commands and snapshot, on short runs of the default session."""

import json
import pickle

import numpy as np
import pytest

from app.control.faults import FAULT_PRESETS
from app.haptics.safety import SafetyState
from app.session.build import build_engine
from app.session.engine import SessionState
from app.session.scenario import default_scenario

READY, RUNNING, PAUSED, STOPPED = (SessionState.READY, SessionState.RUNNING,
                                   SessionState.PAUSED, SessionState.STOPPED)


@pytest.fixture
def engine():
    eng = build_engine(default_scenario())
    yield eng
    eng.device.close()


def ticks(engine, seconds):
    for _ in range(int(seconds / engine.device.period)):
        engine.step()


def test_ready_until_started_then_paused_and_resumed(engine):
    """The device is live in every state; the world and the mission clock only once started."""
    assert engine.state == READY
    engine.set_hand_target((0.018, 0.0))
    ticks(engine, 0.5)
    assert engine.mission_time == 0.0 and engine.t == pytest.approx(0.5)
    assert engine.snapshot().handle_xy[0] > 0.003  # the handle moves under the hand
    assert engine.world.robot_pose == engine.world_spec.start_pose
    engine.start()
    ticks(engine, 0.5)
    assert engine.state == RUNNING and engine.mission_time == pytest.approx(0.5)
    moved = engine.world.robot_pose
    assert moved != engine.world_spec.start_pose
    engine.pause()
    ticks(engine, 0.2)
    assert engine.state == PAUSED and engine.mission_time == pytest.approx(0.5)
    assert engine.world.robot_pose == moved


def test_live_hand_forward_drives_the_robot_forward_and_release_stops_it(engine):
    engine.start()
    x0 = engine.world.robot_pose[0]
    engine.set_hand_target((0.018, 0.0))
    ticks(engine, 2.0)
    snap = engine.snapshot()
    assert snap.handle_xy[0] > 0.006
    assert snap.robot_command[0] > 0.1 and snap.robot_pose[0] > x0 + 0.1
    engine.release_hand()
    ticks(engine, 1.0)
    assert abs(engine.snapshot().handle_xy[0]) < 0.001
    assert engine.world.robot_velocity[0] < 0.02


def test_estop_holds_then_turns_forces_off_and_stops_the_robot(engine):
    engine.start()
    engine.set_hand_target((0.018, 0.0))
    ticks(engine, 1.0)
    engine.estop()
    ticks(engine, 1.0)
    snap = engine.snapshot()
    assert snap.state == STOPPED and snap.safety_state == SafetyState.OFF
    assert "e-stop" in snap.safety_reason or "forces off" in snap.safety_reason
    assert snap.robot_command == (0.0, 0.0)
    assert np.all(snap.tau_applied == 0)


def test_faults_and_controller_change_live(engine):
    engine.start()
    engine.inject_faults(FAULT_PRESETS["haptic"])
    ticks(engine, 0.1)
    snap = engine.snapshot()
    preset_legs = sorted(f.leg for f in FAULT_PRESETS["haptic"].legs)
    assert [i + 1 for i, f in enumerate(snap.faulty) if f] == preset_legs == [2, 4, 6]
    engine.set_leg_fault(1, 0.5, 0.2)
    ticks(engine, 0.01)
    assert engine.snapshot().faulty[0] and engine.snapshot().rho[0] == pytest.approx(0.5)
    engine.clear_faults()
    engine.set_controller("ftc-nftsmc1")
    ticks(engine, 0.5)
    snap = engine.snapshot()
    assert not any(snap.faulty) and snap.controller == "FTC-NFTSMC1"
    assert snap.safety_state == SafetyState.RUNNING
    assert np.max(np.abs(snap.tracking_error[:3])) < 1e-3


def test_snapshot_pickles_for_the_ui_process(engine):
    engine.start()
    ticks(engine, 0.3)
    snap = pickle.loads(pickle.dumps(engine.snapshot()))
    assert snap.scan_ranges.shape == (360,) and snap.world_name == "thesis-course"
    assert snap.path.shape[1] == 2


def test_reset_returns_to_the_start(engine):
    engine.start()
    engine.set_hand_target((0.018, 0.0))
    ticks(engine, 1.5)
    engine.reset()
    assert engine.state == READY and engine.t == 0.0 and engine.mission_time == 0.0
    assert engine.world.robot_pose == engine.world_spec.start_pose


def test_states_keep_their_words_in_snapshots_and_json(engine):
    """The StrEnums are the strings the UI, the files and earlier recordings use."""
    engine.start()
    ticks(engine, 0.05)
    snap = pickle.loads(pickle.dumps(engine.snapshot()))
    assert snap.state == "running" and snap.safety_state == "running"
    assert json.loads(json.dumps({"s": snap.state, "d": snap.safety_state})) == {
        "s": "running", "d": "running"}
    assert f"{snap.state}" == "running" and snap.state is SessionState.RUNNING
    assert [s.value for s in SessionState] == ["ready", "running", "paused", "stopped", "done"]
    assert [s.value for s in SafetyState] == ["running", "holding", "off"]


class CountingOperator:
    """An `Operator` that records what the engine asks of it."""

    def __init__(self) -> None:
        self.resets, self.worlds, self.targets = 0, [], 0

    def hand_wrench(self, t, handle_offset, handle_velocity):
        return np.array([3.0, 0.0, 0.0, 0.0, 0.0, 0.0])

    def hand_target(self, t):
        self.targets += 1
        return np.array([0.004, 0.0, 0.0, 0.0, 0.0, 0.0])

    def reset(self) -> None:
        self.resets += 1

    def update(self, world) -> None:
        self.worlds.append(world)


def test_a_scripted_operator_is_reset_updated_at_the_world_rate_and_shown(engine):
    op = CountingOperator()
    engine.set_operator(op)
    assert op.resets == 1
    engine.start()
    ticks(engine, 0.1)                       # 100 ticks: 10 world steps of 10 ms
    assert len(op.worlds) == 10 and all(w is engine.world for w in op.worlds)
    snap = engine.snapshot()
    assert snap.hand_target is not None and snap.hand_target[0] == pytest.approx(0.004)
    assert snap.wrench_hand[0] > 1.0         # its push reaches the sensor
    engine.reset()
    assert op.resets == 2
    engine.set_operator(None)                # the live hand again: released, no target
    assert engine.snapshot().hand_target is None
