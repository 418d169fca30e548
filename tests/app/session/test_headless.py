"""Headless scenario tests: the thesis teleoperation end to end, and what feedback changes."""

import json

import numpy as np
import pytest

from app.recording.timeseries import column, read_timeseries
from app.session.headless import WALL_CLOCK_METRICS, run_scenario
from app.session.scenario import load_scenario, with_overrides


@pytest.fixture(scope="module")
def thesis(tmp_path_factory):
    out = tmp_path_factory.mktemp("thesis")
    scenario = with_overrides(load_scenario("thesis-teleop"), record_viser=False)
    return run_scenario(scenario, out).metrics, out


@pytest.fixture(scope="module")
def careless_off():
    return run_scenario(load_scenario("careless-no-feedback")).metrics


@pytest.fixture(scope="module")
def careless_on(tmp_path_factory):
    out = tmp_path_factory.mktemp("careless-on")
    scenario = with_overrides(load_scenario("careless-feedback"), record_viser=False)
    return run_scenario(scenario, out).metrics, out


def test_thesis_scenario_completes_without_collisions_and_tracks_the_handle(thesis):
    m, out = thesis
    assert m["completed"] and m["outcome"] == "ok"
    assert m["collisions"] == 0
    assert m["mae_handle_x_after_fault_m"] < 2e-3 and m["mae_handle_y_after_fault_m"] < 2e-3
    assert json.loads((out / "metrics.json").read_text())["collisions"] == 0
    for key in ("completed", "completion_time_s", "collisions", "min_clearance_m",
                "path_length_m", "mae_handle_x_m", "mae_handle_y_m", "max_feedback_force_n",
                "realtime_factor"):
        assert key in m
    for name in ("timeseries.csv", "operator.npz", "teleop.png", "path.png"):
        assert (out / name).stat().st_size > 0


def test_careless_pilot_collides_without_feedback_and_less_with_it(careless_off, careless_on):
    m_on, out = careless_on
    assert careless_off["collisions"] >= 1
    assert m_on["collisions"] < careless_off["collisions"]
    assert m_on["max_feedback_force_n"] > 1.0 and careless_off["max_feedback_force_n"] == 0.0


def test_contact_force_rises_near_obstacles(careless_on):
    _, out = careless_on
    data = read_timeseries(out / "timeseries.csv")
    contact = np.hypot(column(data, "hand_fx"), column(data, "hand_fy"))
    near = column(data, "clearance") < 0.25
    far = column(data, "clearance") > 0.6
    assert near.any() and far.any()
    # The hand pushes against the rendered feedback: more force on the handle near obstacles.
    assert np.percentile(contact[near], 90) > np.percentile(contact[far], 90) + 0.5


def test_same_seed_gives_identical_metrics(thesis):
    short = with_overrides(load_scenario("thesis-teleop"), duration=12.0, record_viser=False)
    a, b = run_scenario(short).metrics, run_scenario(short).metrics
    for key in WALL_CLOCK_METRICS:
        a.pop(key), b.pop(key)
    assert a == b


def test_replay_reproduces_the_recorded_robot_path(tmp_path):
    from app.session.scenario import ReplayChoice

    base = with_overrides(load_scenario("thesis-teleop"), duration=15.0, record_viser=False)
    original = run_scenario(base, tmp_path / "original")
    assert {f.name for f in original.files} == {"metrics.json", "timeseries.csv", "operator.npz",
                                                "teleop.png", "path.png"}
    assert all(f.parent == tmp_path / "original" and f.stat().st_size > 0
               for f in original.files)
    replay = with_overrides(base, operator=ReplayChoice(str(tmp_path / "original")))
    run_scenario(replay, tmp_path / "replay")
    a = read_timeseries(tmp_path / "original" / "timeseries.csv")
    b = read_timeseries(tmp_path / "replay" / "timeseries.csv")
    assert len(a) == len(b)
    path_a = np.column_stack([column(a, "robot_x"), column(a, "robot_y")])
    path_b = np.column_stack([column(b, "robot_x"), column(b, "robot_y")])
    assert np.linalg.norm(path_a[-1] - path_a[0]) > 0.5  # the robot really went somewhere
    assert np.max(np.linalg.norm(path_a - path_b, axis=1)) < 1e-3


def test_nftsmc_under_the_same_faults_tracks_the_handle_worse(thesis):
    m_proposed, _ = thesis
    short = with_overrides(load_scenario("compare-nftsmc"), duration=40.0, record_viser=False)
    m = run_scenario(short).metrics
    if m["outcome"] == "ok":
        assert m["mae_handle_x_after_fault_m"] > 2 * m_proposed["mae_handle_x_after_fault_m"]
    else:  # it could not hold the handle at all: the safety stopped it
        assert m["outcome"].startswith("safe-stop")


def test_a_run_without_out_writes_nothing_and_returns_its_closed_device_and_events():
    from app.devices.simulated import SimulatedDevice
    from app.session.build import description_of

    scenario = with_overrides(load_scenario("thesis-teleop"), duration=0.5, record_viser=False)
    device = SimulatedDevice(description_of(scenario), seed=scenario.seed)
    result = run_scenario(scenario, device=device)
    assert result.device is device and result.files == ()
    assert result.metrics["duration_s"] == pytest.approx(0.5, abs=2e-3)
    assert result.safety_events == () and result.metrics["outcome"] == "ok"


def test_the_engine_view_records_what_the_snapshot_shows():
    """The headless rows (a view of the engine) and the UI's rows (its snapshot) agree
    column by column, the loop time `t` too (whatever the session's state)."""
    from app.recording.timeseries import COLUMNS, timeseries_row
    from app.session.build import build_engine
    from app.session.headless import EngineTick

    engine = build_engine(load_scenario("careless-feedback"))
    try:
        engine.start()
        for _ in range(3000):   # 3 s: the robot moves, feedback and faults can show
            engine.step()
        engine.pause()          # the mission clock stops, the loop's does not
        for _ in range(7):
            engine.step()
        a, b = timeseries_row(EngineTick(engine)), timeseries_row(engine.snapshot())
    finally:
        engine.device.close()
    assert len(a) == len(b) == len(COLUMNS)
    assert a == b and a[0] == pytest.approx(3.006) and engine.snapshot().t < 3.001
    assert any(a[COLUMNS.index(c)] != 0 for c in ("robot_x", "cmd_v", "hand_fx"))
