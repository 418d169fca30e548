"""Recording a session: the time series of what a user watches, and the operator's input.

`Recorder.sample(engine)` is called every haptic tick. It streams to disk as the
run goes, so memory stays flat in the run's length:
- timeseries.csv, a row every `every` ticks (default 10: 100 Hz at 1 kHz),
  written in blocks of `BLOCK_ROWS` rows;
- operator.npz (for `replay`), the hand's wrench of every tick, appended to a
  temporary raw file and packed into the archive by `close()`.
Columns (`COLUMNS`, units in the README): time; measured pose and admittance
reference [m, rad]; tracking error; handle x, y [m]; the hand's wrench (base
frame) [N, N m]; feedback force (handle frame) [N]; commanded and applied leg
forces [N]; per-leg rho and bias [N]; safety state (0 running, 1 holding,
2 off); robot pose [m, rad], commanded and actual (v [m/s], omega [rad/s]);
clearance [m]; collisions.

What the run's metrics and figures need is kept as it goes: running sums
(`TrackingStats`) and a thinned copy of the plotted columns (`PlotTrace`, at
most 2 * `PlotTrace.max_rows` rows, thinned by halving).
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np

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
SAFETY_CODES = {"running": 0, "holding": 1, "off": 2}
PLOT_COLUMNS = ("t", "handle_x", "handle_y", "hand_fx", "hand_fy", "feedback_fx", "feedback_fy",
                "robot_x", "robot_y", "robot_yaw")
BLOCK_ROWS = 1000  # time-series rows (and 4 x as many hand wrenches) buffered per write
_IDX = {name: COLUMNS.index(name) for name in COLUMNS}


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

    def metrics(self) -> dict:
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


class Recorder:
    """Streams a session's time series and hand input into `out` (nothing when None)."""

    def __init__(self, out: Path | None, every: int = 10, fault_start: float | None = None
                 ) -> None:
        self.every = every
        self.period = 0.001
        self.stats = TrackingStats(fault_start)
        self.trace = PlotTrace()
        self.out = out
        self._rows: list[list[float]] = []
        self._hand = np.empty((4 * BLOCK_ROWS, 6))
        self._n_hand = 0
        self._csv = self._hand_file = None
        if out is not None:
            self._csv = (out / "timeseries.csv").open("w")
            self._csv.write(",".join(COLUMNS) + "\n")
            self._hand_file = (out / ".operator.hand_wrench.tmp").open("wb")

    def sample(self, engine) -> None:
        self.period = engine.device.period
        if self.out is not None:
            self._hand[self._n_hand] = engine.loop.hand_wrench_applied
            self._n_hand += 1
            if self._n_hand == len(self._hand):
                self._flush_hand()
        if (engine.ticks - 1) % self.every == 0:
            row = self._row(engine)
            self.stats.add(row)
            self.trace.add(row)
            if self.out is not None:
                self._rows.append(row)
                if len(self._rows) >= BLOCK_ROWS:
                    self._flush_rows()

    @staticmethod
    def _row(engine) -> list[float]:
        s, w = engine.sample, engine.world
        f = engine._feedback_force  # noqa: SLF001 - the engine's own rendered force
        return [s.t, *s.pose.tolist(), *s.reference.pose.tolist(), *s.tracking_error.tolist(),
                *s.handle_offset[:2].tolist(), *s.wrench_hand.tolist(), float(f[0]), float(f[1]),
                *s.tau_command.tolist(), *s.tau_applied.tolist(), *s.faults.rho.tolist(),
                *s.faults.bias.tolist(), SAFETY_CODES[s.safety_state], *w.robot_pose,
                *w.command, *w.robot_velocity, float(w.clearance), w.collisions]

    def _flush_rows(self) -> None:
        if self._rows:
            np.savetxt(self._csv, np.array(self._rows, dtype=float), delimiter=",", fmt="%.9g")
            self._rows.clear()

    def _flush_hand(self) -> None:
        self._hand_file.write(self._hand[:self._n_hand].astype("<f8").tobytes())
        self._n_hand = 0

    def close(self) -> list[Path]:
        """Finish timeseries.csv and pack operator.npz; the files written."""
        if self.out is None or self._csv is None:
            return []
        self._flush_rows()
        self._csv.close()
        self._flush_hand()
        self._hand_file.close()
        self._csv = None
        raw = self.out / ".operator.hand_wrench.tmp"
        npz = self.out / "operator.npz"
        _pack_operator(npz, raw, self.period)
        raw.unlink()
        return [self.out / "timeseries.csv", npz]

    def discard(self) -> None:
        """Close the files after a failure (the time series is kept as far as it got)."""
        if self._csv is not None:
            self._flush_rows()
            self._csv.close()
            self._hand_file.close()
            self._csv = None
            (self.out / ".operator.hand_wrench.tmp").unlink(missing_ok=True)


def _pack_operator(npz: Path, raw: Path, period: float) -> None:
    """operator.npz (hand_wrench (n, 6) [N, N m], period [s]) from the raw rows, in chunks
    (np.load reads it like `np.savez_compressed`'s)."""
    n = raw.stat().st_size // 48
    with zipfile.ZipFile(npz, "w", compression=zipfile.ZIP_DEFLATED) as zf:
        with zf.open("hand_wrench.npy", "w", force_zip64=True) as f, raw.open("rb") as src:
            np.lib.format.write_array_header_1_0(
                f, {"descr": "<f8", "fortran_order": False, "shape": (n, 6)})
            while chunk := src.read(1 << 20):
                f.write(chunk)
        with zf.open("period.npy", "w") as f:
            np.lib.format.write_array(f, np.array(period))


def column(data: np.ndarray, name: str, columns: tuple[str, ...] = COLUMNS) -> np.ndarray:
    return data[:, columns.index(name)]


def read_timeseries(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
