"""Recording a session: the time series of what a user watches, and the operator's input.

`Recorder.sample(engine)` is called every haptic tick; it keeps the hand's
wrench of every tick (for `replay`) and a row of the time series every
`every` ticks (default 10: 100 Hz at 1 kHz). Columns (`COLUMNS`, units in the
README): time; measured pose and admittance reference [m, rad]; tracking error;
handle x, y [m]; the hand's wrench (base frame) [N, N m]; feedback force
(handle frame) [N]; commanded and applied leg forces [N]; per-leg rho and bias
[N]; safety state (0 running, 1 holding, 2 off); robot pose [m, rad],
commanded and actual (v [m/s], omega [rad/s]); clearance [m]; collisions.
"""

from __future__ import annotations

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


class Recorder:
    """Collects a session's time series and hand input in memory; `write` saves them."""

    def __init__(self, every: int = 10, snapshot_every: int = 33) -> None:
        self.every, self.snapshot_every = every, snapshot_every
        self.rows: list[list[float]] = []
        self.hand: list[np.ndarray] = []
        self.snapshots: list = []
        self.period = 0.001

    def sample(self, engine) -> None:
        loop = engine.loop
        self.period = engine.device.period
        self.hand.append(loop.hand_wrench_applied)
        k = engine.ticks - 1
        if k % self.every == 0:
            self.rows.append(self._row(engine))
        if self.snapshot_every and k % self.snapshot_every == 0:
            self.snapshots.append(engine.snapshot())

    @staticmethod
    def _row(engine) -> list[float]:
        s, w = engine.sample, engine.world
        f = engine._feedback_force  # noqa: SLF001 - the engine's own rendered force
        return [s.t, *s.pose.tolist(), *s.reference.pose.tolist(), *s.tracking_error.tolist(),
                *s.handle_offset[:2].tolist(), *s.wrench_hand.tolist(), float(f[0]), float(f[1]),
                *s.tau_command.tolist(), *s.tau_applied.tolist(), *s.faults.rho.tolist(),
                *s.faults.bias.tolist(), SAFETY_CODES[s.safety_state], *w.robot_pose,
                *w.command, *w.robot_velocity, float(w.clearance), w.collisions]

    def table(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, len(COLUMNS))

    def write(self, out: Path) -> list[Path]:
        """timeseries.csv and operator.npz in `out`."""
        data = self.table()
        csv = out / "timeseries.csv"
        np.savetxt(csv, data, delimiter=",", header=",".join(COLUMNS), comments="", fmt="%.9g")
        npz = out / "operator.npz"
        np.savez_compressed(npz, hand_wrench=np.array(self.hand).reshape(-1, 6),
                            period=self.period)
        return [csv, npz]


def column(data: np.ndarray, name: str) -> np.ndarray:
    return data[:, COLUMNS.index(name)]


def read_timeseries(path: Path) -> np.ndarray:
    return np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
