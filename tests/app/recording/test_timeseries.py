"""What a run keeps in memory is bounded whatever its length; the streamed files load; the
UI's recording and the headless runs write one time-series format."""

from __future__ import annotations

import io

import numpy as np

from app.recording.operator_file import BLOCK_WRENCHES, OperatorRecorder, pack_operator
from app.recording.timeseries import (
    BLOCK_ROWS,
    COLUMNS,
    PLOT_COLUMNS,
    PlotTrace,
    TimeseriesRecorder,
    column,
    read_timeseries,
    timeseries_row,
)
from app.recording.viser_file import MAX_PATH_POINTS, thin_path
from app.session.operators import ReplayOperator


def test_plot_trace_is_bounded_and_evenly_thinned():
    trace = PlotTrace()
    n = 9 * PlotTrace.max_rows + 123
    for k in range(n):
        trace.add([k * 0.01] + [0.0] * (len(COLUMNS) - 1))
    data = trace.table()
    assert len(data) < 2 * PlotTrace.max_rows
    t = column(data, "t", PLOT_COLUMNS)
    assert t[0] == 0.0 and np.allclose(np.diff(t), trace.stride * 0.01)
    assert t[-1] > (n - 1 - trace.stride) * 0.01  # reaches the end of the run


def test_thin_path_keeps_the_ends_and_at_most_the_budget():
    for n in (1, 2, MAX_PATH_POINTS, MAX_PATH_POINTS + 1, 10 * MAX_PATH_POINTS + 7):
        path = np.column_stack([np.arange(n), np.zeros(n)]).astype(float)
        thin = thin_path(path)
        assert len(thin) <= MAX_PATH_POINTS + 1
        assert thin[0, 0] == 0 and thin[-1, 0] == n - 1


def test_the_streamed_operator_archive_replays(tmp_path):
    wrenches = np.random.default_rng(0).normal(size=(2500, 6))
    raw = tmp_path / "raw"
    raw.write_bytes(wrenches.astype("<f8").tobytes())
    pack_operator(tmp_path / "operator.npz", raw, 0.001)
    replay = ReplayOperator.load(tmp_path)
    np.testing.assert_array_equal(replay.wrenches, wrenches)
    assert replay.period == 0.001


def test_the_operator_recorder_streams_every_wrench_across_blocks(tmp_path):
    wrenches = np.random.default_rng(1).normal(size=(BLOCK_WRENCHES + 17, 6))
    rec = OperatorRecorder(tmp_path)
    for w in wrenches:
        rec.add(w)
    assert rec.close(0.0005) == tmp_path / "operator.npz"
    replay = ReplayOperator.load(tmp_path)
    np.testing.assert_array_equal(replay.wrenches, wrenches)
    assert replay.period == 0.0005 and sorted(p.name for p in tmp_path.iterdir()) == [
        "operator.npz"]


class _State:
    """A `RecordedState` whose every number tells its row apart."""

    def __init__(self, k: int) -> None:
        v = float(k)
        self.loop_t = 0.01 * k
        self.pose = self.reference = self.tracking_error = np.full(6, v)
        self.handle_xy = self.feedback_force = np.full(2, -v)
        self.wrench_hand = self.tau_command = self.tau_applied = np.full(6, 2 * v)
        self.rho, self.bias = np.full(6, 0.5), np.full(6, 0.25 * v)
        self.safety_state = ("running", "holding", "off")[k % 3]
        self.robot_pose, self.robot_command, self.robot_velocity = (v, -v, 0.1), (0.2, v), (v, 0.3)
        self.clearance, self.collisions = 1.0 / (k + 1), k


def test_the_recorder_writes_every_row_in_columns_order_across_blocks():
    stream = io.StringIO()
    rec = TimeseriesRecorder(stream, fault_start=0.5)
    n = BLOCK_ROWS + 42
    for k in range(n):
        rec.add(_State(k))
    rec.flush()
    stream.seek(0)
    assert stream.readline().strip() == ",".join(COLUMNS)
    data = np.loadtxt(stream, delimiter=",", ndmin=2)
    assert data.shape == (n, len(COLUMNS))
    np.testing.assert_allclose(data[7], timeseries_row(_State(7)), rtol=1e-9)
    assert column(data, "safety")[:3].tolist() == [0, 1, 2]
    assert column(data, "collisions")[-1] == n - 1
    assert rec.stats.rows == n and rec.trace.table().shape == (n, len(PLOT_COLUMNS))
    # the mean |err_x| counts running rows only (every third), from the fault at 0.5 s
    running = [k for k in range(n) if k % 3 == 0]
    after = [k for k in running if 0.01 * k >= 0.5]
    m = rec.stats.metrics()
    assert m["mae_handle_x_m"] == np.mean(running) and m["mae_handle_x_after_fault_m"] == (
        np.mean(after))


def _snapshot(k: int):
    """A whole `Snapshot` carrying `_State(k)`'s numbers."""
    from app.recording.snapshot import Snapshot

    s = _State(k)
    return Snapshot(
        t=0.0, loop_t=s.loop_t, state="paused", status="", controller="Proposed",
        gains_preset="simulation",
        pose=s.pose, reference=s.reference, tracking_error=s.tracking_error,
        handle_xy=s.handle_xy, wrench_hand=s.wrench_hand, wrench_sensor=np.zeros(6),
        feedback_force=s.feedback_force, tau_command=s.tau_command, tau_applied=s.tau_applied,
        leg_limit=17.0, rho=s.rho, bias=s.bias, faulty=(False,) * 6, faults_name="none",
        safety_state=s.safety_state, safety_reason=None, feedback_enabled=True,
        hand_target=None, world_name="thesis-course", robot_pose=s.robot_pose,
        robot_velocity=s.robot_velocity, robot_command=s.robot_command, scan_ranges=None,
        scan_pose=None, scan_angle_min=0.0, scan_angle_increment=0.0,
        path=np.zeros((1, 2)), collisions=s.collisions, clearance=s.clearance)


def test_the_ui_recording_writes_the_headless_format(tmp_path):
    from app.recording.live import LiveRecorder

    class Serializer:
        def __init__(self) -> None:
            self.sleeps: list[float] = []

        def insert_sleep(self, s: float) -> None:
            self.sleeps.append(s)

        def serialize(self) -> bytes:
            return b"viser %d" % len(self.sleeps)

    class Server:
        def get_scene_serializer(self) -> Serializer:
            return Serializer()

    rec = LiveRecorder(Server(), handle_height=0.05)
    rec.frame(_snapshot(0))          # not recording: nothing kept
    rec.start()
    for k in range(1, 4):
        rec.frame(_snapshot(k))
    rec.stop()
    rec.frame(_snapshot(9))          # stopped: nothing kept
    assert rec.viser_bytes == b"viser 3" and rec.mcap_bytes
    (tmp_path / "session.csv").write_text(rec.csv_text())
    data = read_timeseries(tmp_path / "session.csv")
    assert (tmp_path / "session.csv").read_text().split("\n")[0] == ",".join(COLUMNS)
    assert column(data, "t").tolist() == [0.01, 0.02, 0.03]
    assert column(data, "collisions").tolist() == [1, 2, 3]
