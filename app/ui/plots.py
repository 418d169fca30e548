"""Live plots (uPlot) over the last `WINDOW_S` seconds of snapshots.

Each plot is re-sent whole on every frame (uPlot has no append); at 30 Hz and
300 points a frame costs about 0.1 ms per plot (notes §7).
"""

from __future__ import annotations

from collections import deque

import numpy as np
import viser
import viser.uplot as up

WINDOW_S = 10.0
COLOURS = ("#d62728", "#2ca02c", "#1f77b4", "#ff7f0e", "#9467bd", "#8c564b")

# title -> (series labels, extractor(snapshot) -> values)
PLOTS = {
    "Tracking error [mm, mrad]": (("x", "y", "z", "roll", "pitch", "yaw"),
                                  lambda s: np.asarray(s.tracking_error, float) * 1e3),
    "Leg forces [N]": (tuple(f"leg {i}" for i in range(1, 7)),
                       lambda s: np.asarray(s.tau_applied, float)),
    "Measured wrench [N, N m]": (("Fx", "Fy", "Fz", "Tx", "Ty", "Tz"),
                                 lambda s: np.asarray(s.wrench_sensor, float)),
    "Feedback force [N]": (("fx", "fy"), lambda s: np.asarray(s.feedback_force, float)),
    "Robot [m/s, rad/s]": (("speed", "turn rate"), lambda s: np.asarray(s.robot_velocity, float)),
}


class Plots:
    """The plot widgets (in the current GUI container) and their data window."""

    def __init__(self, server: viser.ViserServer, maxlen: int = 300) -> None:
        self.t: deque = deque(maxlen=maxlen)
        self.rows: dict[str, deque] = {k: deque(maxlen=maxlen) for k in PLOTS}
        self.handles = {}
        for title, (labels, _) in PLOTS.items():
            series = (up.Series(label="t [s]"),) + tuple(
                up.Series(label=lab, stroke=COLOURS[i], width=1.5) for i, lab in enumerate(labels))
            empty = tuple(np.zeros(1) for _ in range(len(labels) + 1))
            self.handles[title] = server.gui.add_uplot(
                data=empty, series=series, title=title, aspect=2.0,
                scales={"x": up.Scale(time=False, auto=True)}, legend=up.Legend(show=True))

    def clear(self) -> None:
        self.t.clear()
        for rows in self.rows.values():
            rows.clear()

    def update(self, snap) -> None:
        if self.t and snap.t < self.t[-1]:
            self.clear()   # reset or a new world: time went back
        if self.t and snap.t == self.t[-1]:
            return         # paused: nothing new to draw
        self.t.append(snap.t)
        while self.t and self.t[0] < snap.t - WINDOW_S:
            self.t.popleft()
            for rows in self.rows.values():
                rows.popleft()
        for title, (_, extract) in PLOTS.items():
            self.rows[title].append(extract(snap))
        t = np.array(self.t)
        for title, handle in self.handles.items():
            values = np.array(self.rows[title]).T
            handle.data = (t, *values)
