"""Figures of a headless run: handle and contact force (like the thesis's Figure 24), the path."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.recording.timeseries import COLUMNS
from app.recording.timeseries import column as _column


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_teleop(path: Path, data: np.ndarray, columns: tuple[str, ...] = COLUMNS) -> Path:
    """data: rows of `columns` (the time series, or the recorder's thinned plot trace)."""
    plt = _pyplot()

    def column(data, name):
        return _column(data, name, columns)

    t = column(data, "t")
    fig, (a, b) = plt.subplots(2, 1, figsize=(11, 6), sharex=True)
    a.plot(t, column(data, "handle_x") * 1000, label="handle x (speed)")
    a.plot(t, column(data, "handle_y") * 1000, label="handle y (turn rate)")
    a.set_ylabel("handle (mm)")
    a.legend(loc="upper right")
    contact = np.hypot(column(data, "hand_fx"), column(data, "hand_fy"))
    feedback = np.hypot(column(data, "feedback_fx"), column(data, "feedback_fy"))
    b.plot(t, contact, label="contact force on the handle (F/T)")
    b.plot(t, feedback, label="rendered feedback force")
    b.set_ylabel("force (N)")
    b.set_xlabel("time (s)")
    b.legend(loc="upper right")
    for ax in (a, b):
        ax.grid(alpha=0.3)
    fig.suptitle("Teleoperation: movement of the haptic handle and contact force")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def plot_path(path: Path, spec, data: np.ndarray, columns: tuple[str, ...] = COLUMNS) -> Path:
    from app.teleop.world_plot import draw_world

    def column(data, name):
        return _column(data, name, columns)

    xy = np.column_stack([column(data, "robot_x"), column(data, "robot_y")])
    pose = (column(data, "robot_x")[-1], column(data, "robot_y")[-1],
            column(data, "robot_yaw")[-1]) if len(data) else None
    draw_world(spec, pose=pose, path=xy).savefig(path, dpi=110)  # a Figure, not pyplot's
    return path
