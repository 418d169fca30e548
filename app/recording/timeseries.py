"""The session time series: one CSV format for headless runs and the UI's recordings.

`TimeseriesRecorder.add(state)` appends one row of `COLUMNS` built from a
`RecordedState` (a `Snapshot` is one; a headless run passes a view of its
engine) and streams the rows to a text stream in blocks of `BLOCK_ROWS`: a
headless run's `timeseries.csv` (a row every 10 ticks, 100 Hz at 1 kHz) or the
UI's in-memory `session.csv` (a row per UI frame, about 30 Hz).

Columns (`COLUMNS`, units in the README): the haptic loop's time [s] (it runs
in every session state, so a UI recording's clock advances while paused);
measured pose and admittance reference [m, rad]; tracking error; handle x, y
[m]; the hand's wrench (base frame) [N, N m]; feedback force (handle frame)
[N]; commanded and applied leg forces [N]; per-leg rho and bias [N]; safety
state (0 running, 1 holding, 2 off); robot pose [m, rad], commanded and actual
(v [m/s], omega [rad/s]); clearance [m]; collisions.

What a run's metrics and figures need is kept as it goes: running sums
(`TrackingStats`) and a thinned copy of the plotted columns (`PlotTrace`, at
most 2 * `PlotTrace.max_rows` rows, thinned by halving).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Protocol, TextIO

import numpy as np

from app.haptics.safety import SAFETY_CODES, SafetyState

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
LEGS = tuple(str(i) for i in range(1, 7))
COLUMNS = (("t",) + tuple(f"pose_{a}" for a in AXES) + tuple(f"ref_{a}" for a in AXES)
           + tuple(f"err_{a}" for a in AXES) + ("handle_x", "handle_y")
           + tuple(f"hand_{c}" for c in ("fx", "fy", "fz", "mx", "my", "mz"))
           + ("feedback_fx", "feedback_fy")
           + tuple(f"tau_cmd_{i}" for i in LEGS) + tuple(f"tau_{i}" for i in LEGS)
           + tuple(f"rho_{i}" for i in LEGS) + tuple(f"bias_{i}" for i in LEGS)
           + ("safety", "robot_x", "robot_y", "robot_yaw", "cmd_v", "cmd_omega",
              "robot_v", "robot_omega", "clearance", "collisions"))
PLOT_COLUMNS = ("t", "handle_x", "handle_y", "hand_fx", "hand_fy", "feedback_fx", "feedback_fy",
                "robot_x", "robot_y", "robot_yaw")
BLOCK_ROWS = 1000  # time-series rows buffered per write
_IDX = {name: COLUMNS.index(name) for name in COLUMNS}


class RecordedState(Protocol):
    """What one row records, named as in `Snapshot` (frames and units there)."""

    @property
    def loop_t(self) -> float: ...                  # the haptic loop's time [s]: column t
    @property
    def pose(self) -> np.ndarray: ...               # (6,) [m, rad]
    @property
    def reference(self) -> np.ndarray: ...          # (6,) [m, rad]
    @property
    def tracking_error(self) -> np.ndarray: ...     # (6,)
    @property
    def handle_xy(self) -> np.ndarray: ...          # (2,) [m]
    @property
    def wrench_hand(self) -> np.ndarray: ...        # (6,) base frame [N, N m]
    @property
    def feedback_force(self) -> np.ndarray: ...     # (2,) handle frame [N]
    @property
    def tau_command(self) -> np.ndarray: ...        # (6,) [N]
    @property
    def tau_applied(self) -> np.ndarray: ...        # (6,) [N]
    @property
    def rho(self) -> np.ndarray: ...                # (6,)
    @property
    def bias(self) -> np.ndarray: ...               # (6,) [N]
    @property
    def safety_state(self) -> SafetyState: ...      # running | holding | off
    @property
    def robot_pose(self) -> tuple[float, float, float]: ...
    @property
    def robot_command(self) -> tuple[float, float]: ...
    @property
    def robot_velocity(self) -> tuple[float, float]: ...
    @property
    def clearance(self) -> float: ...               # [m]
    @property
    def collisions(self) -> int: ...


def timeseries_row(s: RecordedState) -> list[float]:
    """One row of `COLUMNS`."""
    f = s.feedback_force
    return [s.loop_t, *s.pose.tolist(), *s.reference.tolist(), *s.tracking_error.tolist(),
            *s.handle_xy[:2].tolist(), *s.wrench_hand.tolist(), float(f[0]), float(f[1]),
            *s.tau_command.tolist(), *s.tau_applied.tolist(), *s.rho.tolist(), *s.bias.tolist(),
            SAFETY_CODES[s.safety_state], *s.robot_pose, *s.robot_command, *s.robot_velocity,
            float(s.clearance), s.collisions]


class TrackingStats:
    """Running sums for the metrics over the recorded rows: mean |err_x|, |err_y| while the
    device runs (whole run and from `fault_start` [s]), the largest contact force [N]."""

    def __init__(self, fault_start: float | None) -> None:
        self.fault_start = fault_start
        self.n = self.n_after = 0
        self.sum = np.zeros(2)
        self.sum_after = np.zeros(2)
        self.max_contact = 0.0
        self.rows = 0

    def add(self, row: list[float]) -> None:
        self.rows += 1
        self.max_contact = max(self.max_contact, math.hypot(row[_IDX["hand_fx"]],
                                                            row[_IDX["hand_fy"]]))
        if row[_IDX["safety"]] != 0:
            return
        err = (abs(row[_IDX["err_x"]]), abs(row[_IDX["err_y"]]))
        self.n += 1
        self.sum += err
        if self.fault_start is None or row[0] >= self.fault_start:
            self.n_after += 1
            self.sum_after += err

    def metrics(self) -> dict[str, float | None]:
        mae = (self.sum / self.n).tolist() if self.n else [None, None]
        after = (self.sum_after / self.n_after).tolist() if self.n_after else [None, None]
        return {"mae_handle_x_m": mae[0], "mae_handle_y_m": mae[1],
                "mae_handle_x_after_fault_m": after[0], "mae_handle_y_after_fault_m": after[1],
                "max_contact_force_n": self.max_contact if self.rows else None}


class PlotTrace:
    """The plotted columns of every `stride`-th row; when `2 * max_rows` rows are held,
    every other one is dropped and the stride doubles (the figures are ~1200 px wide)."""

    max_rows = 10_000

    def __init__(self) -> None:
        self.stride, self._k = 1, 0
        self._rows: list[tuple[float, ...]] = []
        self._cols = [COLUMNS.index(c) for c in PLOT_COLUMNS]

    def add(self, row: list[float]) -> None:
        if self._k % self.stride == 0:
            self._rows.append(tuple(row[i] for i in self._cols))
            if len(self._rows) >= 2 * self.max_rows:
                self._rows = self._rows[::2]
                self.stride *= 2
        self._k += 1

    def table(self) -> np.ndarray:
        """(n, len(PLOT_COLUMNS)); read it with `column(data, name, PLOT_COLUMNS)`."""
        return np.array(self._rows, dtype=float).reshape(-1, len(PLOT_COLUMNS))


class TimeseriesRecorder:
    """Rows of `COLUMNS` into `stream` (the header first; None: only the sums and the
    trace), with the run's `TrackingStats` (faults from `fault_start` [s]) and `PlotTrace`.
    `flush()` writes the buffered rows; the stream stays the caller's to close."""

    def __init__(self, stream: TextIO | None, fault_start: float | None = None) -> None:
        self.stream = stream
        self.stats = TrackingStats(fault_start)
        self.trace = PlotTrace()
        self._rows: list[list[float]] = []
        if stream is not None:
            stream.write(",".join(COLUMNS) + "\n")

    def add(self, state: RecordedState) -> None:
        row = timeseries_row(state)
        self.stats.add(row)
        self.trace.add(row)
        if self.stream is not None:
            self._rows.append(row)
            if len(self._rows) >= BLOCK_ROWS:
                self.flush()

    def flush(self) -> None:
        if self.stream is not None and self._rows:
            np.savetxt(self.stream, np.array(self._rows, dtype=float), delimiter=",",
                       fmt="%.9g")
            self._rows.clear()


def column(data: np.ndarray, name: str, columns: tuple[str, ...] = COLUMNS) -> np.ndarray:
    return data[:, columns.index(name)]


def read_timeseries(path: Path) -> np.ndarray:
    """A time series file's rows (n, len(COLUMNS)), the header skipped."""
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
