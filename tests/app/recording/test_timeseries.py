"""What a run keeps in memory is bounded whatever its length; the streamed archive loads."""

from __future__ import annotations

import numpy as np

from app.recording.timeseries import COLUMNS, PLOT_COLUMNS, PlotTrace, _pack_operator, column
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
    _pack_operator(tmp_path / "operator.npz", raw, 0.001)
    replay = ReplayOperator.load(tmp_path)
    np.testing.assert_array_equal(replay.wrenches, wrenches)
    assert replay.period == 0.001
