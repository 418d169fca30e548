"""Session recording in the UI: the scene as a `.viser` file and the time series as CSV.

The `.viser` recording comes from viser's scene serializer (scene messages
only, played back by viser's client with `?playbackPath=`); the CSV has one
row per UI frame (about 30 Hz) with the snapshot's numeric fields.
"""

from __future__ import annotations

import csv
import io
import threading
import time

import numpy as np

COLUMNS = (["t_s", "state"] + [f"pose_{k}" for k in ("x", "y", "z", "roll", "pitch", "yaw")]
           + [f"err_{k}" for k in ("x", "y", "z", "roll", "pitch", "yaw")]
           + [f"tau_leg{i}_N" for i in range(1, 7)]
           + [f"wrench_{k}" for k in ("fx", "fy", "fz", "tx", "ty", "tz")]
           + ["feedback_fx_N", "feedback_fy_N", "robot_x_m", "robot_y_m", "robot_yaw_rad",
              "robot_v_mps", "robot_omega_radps", "collisions", "clearance_m", "faulty_legs"])


def csv_row(snap) -> list:
    faulty = "".join(str(i + 1) for i, f in enumerate(snap.faulty) if f)
    return ([f"{snap.t:.3f}", snap.state]
            + [f"{v:.6g}" for v in np.concatenate([snap.pose, snap.tracking_error,
                                                     snap.tau_applied, snap.wrench_sensor,
                                                     snap.feedback_force, snap.robot_pose,
                                                     snap.robot_velocity])]
            + [snap.collisions, f"{snap.clearance:.4g}", faulty])


class Recorder:
    """start() / frame(snap) / stop(); then `viser_bytes`, `csv_text()` and `mcap_bytes`
    hold the session. handle_height: the device's sensing site above its platform [m]
    (the MCAP's handle frame)."""

    def __init__(self, server, handle_height: float) -> None:
        self.server = server
        self.handle_height = handle_height
        self.serializer = None
        self.rows: list = []
        self.viser_bytes: bytes | None = None
        self.mcap = None
        self.mcap_bytes: bytes | None = None
        self._lock = threading.Lock()   # frames (UI thread) against stop (a callback)
        self._last_wall = 0.0

    @property
    def recording(self) -> bool:
        return self.serializer is not None

    def start(self) -> None:
        from app.recording.mcap_file import McapBuffer

        with self._lock:
            self.serializer = self.server.get_scene_serializer()
            self.rows, self.viser_bytes = [], None
            self.mcap, self.mcap_bytes = McapBuffer(self.handle_height), None
        self._last_wall = time.perf_counter()

    def frame(self, snap) -> None:
        """After the scene update of a frame: advance the recording's clock, keep the row."""
        with self._lock:
            if self.serializer is None:
                return
            now = time.perf_counter()
            self.serializer.insert_sleep(now - self._last_wall)
            self._last_wall = now
            self.rows.append(csv_row(snap))
            self.mcap.log(snap)

    def stop(self) -> None:
        with self._lock:
            if self.serializer is not None:
                self.viser_bytes = self.serializer.serialize()
                self.serializer = None
                self.mcap_bytes, self.mcap = self.mcap.close(), None

    def csv_text(self) -> str:
        out = io.StringIO()
        writer = csv.writer(out)
        writer.writerow(COLUMNS)
        writer.writerows(self.rows)
        return out.getvalue()
