"""Live plots (uPlot) over the last `WINDOW_S` seconds of snapshots.

Each plot is re-sent whole on every frame (uPlot has no append); at 30 Hz and
300 points a frame costs about 0.1 ms per plot (docs/ui.md).
"""

from __future__ import annotations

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
    """The plot widgets (in the current GUI container) and their data window.

    The window is a preallocated array per plot, shifted by one row when full,
    so a frame costs a memmove, not a list-to-array conversion.
    """

    def __init__(self, server: viser.ViserServer, maxlen: int = 300) -> None:
        self.maxlen = maxlen
        self.t = np.zeros(maxlen)
        self.rows = {k: np.zeros((maxlen, len(labels))) for k, (labels, _) in PLOTS.items()}
        self.n = 0
        self.handles = {}
        for title, (labels, _) in PLOTS.items():
            series = (up.Series(label="t [s]"),) + tuple(
                up.Series(label=lab, stroke=COLOURS[i], width=1.5) for i, lab in enumerate(labels))
            empty = tuple(np.zeros(1) for _ in range(len(labels) + 1))
            self.handles[title] = server.gui.add_uplot(
                data=empty, series=series, title=title, aspect=2.0,
                scales={"x": up.Scale(time=False, auto=True)}, legend=up.Legend(show=True))

    def clear(self) -> None:
        self.n = 0

    def update(self, snap) -> None:
        n = self.n
        if n and snap.t < self.t[n - 1]:
            n = 0          # reset or a new world: time went back
        elif n and snap.t == self.t[n - 1]:
            return         # paused: nothing new to draw
        if n == self.maxlen:
            self.t[:-1] = self.t[1:]
            for rows in self.rows.values():
                rows[:-1] = rows[1:]
            n -= 1
        self.t[n] = snap.t
        for title, (_, extract) in PLOTS.items():
            self.rows[title][n] = extract(snap)
        self.n = n = n + 1
        first = int(np.searchsorted(self.t[:n], snap.t - WINDOW_S))
        t = self.t[first:n]
        for title, handle in self.handles.items():
            handle.data = (t, *self.rows[title][first:n].T)
