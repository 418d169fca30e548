"""Figures of merit of a tracking run beyond the MAE: chattering, effort, reaching, peaking.

Pure functions of sampled signals (arrays in, floats out). `signal_metrics`
computes all five (`TrackingResult.metrics` calls it); the reproduction, the campaigns, the
run recordings and the UI status share it so each figure has one definition
(docs/metrics.md).

- chattering_n_per_s: mean over legs and samples of |tau_k - tau_k-1| / dt of
  the commanded leg forces [N/s];
- rms_tau_n, max_tau_n: RMS and maximum |tau| of the commanded leg forces [N];
- reaching_time_s: per axis, the first time after which |s| stays below 1 % of
  its initial value; the worst axis [s]. Only the reaching phase is timed: the
  samples before the first fault onset (a fault knocks s off the surface by
  design; eso_peak and the MAE after the fault measure that), and only axes that
  start off the surface, |s(0)| >= REACHING_MIN_S0 (the others have no reaching
  phase; 1 % of a tiny s(0) lies below what the encoders resolve). An axis that
  never settles in the window gives +inf; no axis to time gives 0;
- eso_peak: the maximum |x3_hat| (any axis) in the 0.5 s after any fault onset
  [m/s^2 or rad/s^2]; 0.0 when there is no onset inside the run or the
  controller has no observer (x3_hat identically 0).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping

import numpy as np

from app.control.faults import FaultSet

METRIC_KEYS = ("chattering_n_per_s", "rms_tau_n", "max_tau_n", "reaching_time_s", "eso_peak")

REACHING_FRACTION = 0.01   # |s| band for the reaching time, relative to |s(0)|
REACHING_MIN_S0 = 1e-3     # |s(0)| below this: the axis starts on the surface [units of s]
PEAK_WINDOW_S = 0.5        # window after a fault onset for eso_peak [s]


def chattering(t: np.ndarray, tau: np.ndarray) -> float:
    """Mean over legs and samples of |tau_k - tau_k-1| / dt [N/s].

    t: sample times (n,) [s]; tau: leg forces (n, m) [N]. 0.0 for fewer than two samples.
    """
    tau = np.asarray(tau, dtype=float)
    if len(t) < 2:
        return 0.0
    rate = np.abs(np.diff(tau, axis=0)) / np.diff(np.asarray(t, dtype=float))[:, None]
    return float(rate.mean())


def rms(tau: np.ndarray) -> float:
    """Root mean square over all legs and samples [N]."""
    tau = np.asarray(tau, dtype=float)
    return float(np.sqrt(np.mean(tau * tau))) if tau.size else 0.0


def peak(tau: np.ndarray) -> float:
    """max |tau| over all legs and samples [N]."""
    tau = np.asarray(tau, dtype=float)
    return float(np.abs(tau).max()) if tau.size else 0.0


def reaching_times(t: np.ndarray, s: np.ndarray,
                   fraction: float = REACHING_FRACTION) -> np.ndarray:
    """Per axis: the first time after which |s| stays below `fraction` |s(0)| [s].

    t: (n,) [s]; s: sliding variable (n, m). +inf for an axis whose last sample is
    still outside the band (it has not settled within the run); 0 for an axis
    with s(0) = 0 that stays at 0, and +inf if it then leaves 0 (no band to stay in).
    """
    t = np.asarray(t, dtype=float)
    a = np.abs(np.asarray(s, dtype=float))
    if a.ndim == 1:
        a = a[:, None]
    out = np.empty(a.shape[1])
    for i in range(a.shape[1]):
        band = fraction * a[0, i]
        outside = np.flatnonzero(a[:, i] >= band) if band > 0 else np.flatnonzero(a[:, i] > 0)
        if outside.size == 0:
            out[i] = t[0]
        elif outside[-1] == len(t) - 1:
            out[i] = math.inf
        else:
            out[i] = t[outside[-1] + 1]
    return out


def reaching_time(t: np.ndarray, s: np.ndarray, fraction: float = REACHING_FRACTION,
                  min_s0: float = 0.0, t_end: float = math.inf) -> float:
    """Worst axis of `reaching_times` over t < t_end, among axes with |s(0)| >= min_s0 [s].

    +inf if such an axis never settles; 0.0 if no axis qualifies.
    """
    t = np.asarray(t, dtype=float)
    s = np.asarray(s, dtype=float)
    if s.ndim == 1:
        s = s[:, None]
    m = t < t_end
    if not m.any():
        return 0.0
    axes = np.abs(s[0]) >= min_s0
    if not axes.any():
        return 0.0
    return float(reaching_times(t[m], s[m][:, axes], fraction).max())


def eso_peak(t: np.ndarray, x3_hat: np.ndarray, onsets: Iterable[float],
             window: float = PEAK_WINDOW_S) -> float:
    """max |x3_hat| over all axes in [onset, onset + window) for every onset.

    0.0 when no onset falls inside the run (nothing to peak after).
    """
    t = np.asarray(t, dtype=float)
    x3 = np.abs(np.asarray(x3_hat, dtype=float))
    best = 0.0
    for t0 in onsets:
        m = (t >= t0) & (t < t0 + window)
        if m.any():
            best = max(best, float(x3[m].max()))
    return best


def onsets_of(faults: FaultSet) -> tuple[float, ...]:
    """Sorted distinct start times [s] of the leg faults of `faults`."""
    return tuple(sorted({float(f.start) for f in faults.legs}))


def signal_metrics(t: np.ndarray, tau_command: np.ndarray, s: np.ndarray, x3_hat: np.ndarray,
                   fault_onsets: tuple[float, ...] = ()) -> dict:
    """The figures of METRIC_KEYS from the sampled signals: t (n,) [s], tau_command (n, 6) [N],
    s (n, 6), x3_hat (n, 6). Samples whose s or x3_hat is not finite (no controller
    ran: the safety supervisor had tripped) are left out."""
    s, x3_hat = np.asarray(s, dtype=float), np.asarray(x3_hat, dtype=float)
    ran = np.isfinite(s).all(axis=1) & np.isfinite(x3_hat).all(axis=1)
    if not ran.all():
        t, tau_command, s, x3_hat = (np.asarray(a)[ran] for a in (t, tau_command, s, x3_hat))
    if len(t) == 0:
        return dict.fromkeys(METRIC_KEYS, 0.0)
    return {
        "chattering_n_per_s": chattering(t, tau_command),
        "rms_tau_n": rms(tau_command),
        "max_tau_n": peak(tau_command),
        "reaching_time_s": reaching_time(t, s, min_s0=REACHING_MIN_S0,
                                         t_end=min(fault_onsets, default=math.inf)),
        "eso_peak": eso_peak(t, x3_hat, fault_onsets),
    }


def json_safe(metrics: Mapping[str, float]) -> dict:
    """`metrics` with non-finite values (a reaching time that never came) as None, for JSON."""
    return {k: (float(v) if v is not None and math.isfinite(v) else None)
            for k, v in metrics.items()}


class MetricsAccumulator:
    """The figures of `signal_metrics` of a running session, without keeping the run.

    `add(t, tau_command, s, x3_hat)` once per control period costs three row copies;
    every `chunk` rows the buffer is folded into running sums (vectorized), so memory
    stays bounded however long the session. `value()` gives the figures so far, equal
    to `signal_metrics` over all samples added (samples with non-finite s or x3_hat
    are left out the same way).
    """

    def __init__(self, fault_onsets: tuple[float, ...] = (), chunk: int = 1000) -> None:
        self.onsets = tuple(sorted(fault_onsets))
        self._t_end = min(self.onsets, default=math.inf)
        self._buf = np.empty((chunk, 19))
        self._n = 0
        self._count = 0                  # samples folded
        self._prev: np.ndarray | None = None  # (t, tau) of the last folded sample
        self._rate_sum = 0.0
        self._sq_sum = 0.0
        self._max = 0.0
        self._peak = 0.0
        self._band: np.ndarray | None = None   # per axis; None before the first sample
        self._timed: np.ndarray | None = None  # axes that start off the surface
        self._settled = np.full(6, math.inf)   # reaching time so far per axis
        self._first = True                     # no sample of the reaching window yet

    def note_onset(self, t0: float) -> None:
        """A fault starts at t0 [s] (not before the samples added so far): its window
        counts for eso_peak and the reaching time is timed up to it."""
        self.onsets = tuple(sorted({*self.onsets, float(t0)}))
        self._t_end = min(self._t_end, float(t0))

    def add(self, t: float, tau_command, s, x3_hat) -> None:
        row = self._buf[self._n]
        row[0] = t
        row[1:7] = tau_command
        row[7:13] = s
        row[13:19] = x3_hat
        self._n += 1
        if self._n == len(self._buf):
            self._fold()

    def value(self) -> dict:
        """The five figures of METRIC_KEYS so far (plain floats)."""
        self._fold()
        if not self._count:
            return dict.fromkeys(METRIC_KEYS, 0.0)
        timed = self._timed   # set with the first sample, so whenever _count > 0
        if timed is None or not timed.any():
            reach = 0.0
        else:
            reach = float(self._settled[timed].max())
        return {"chattering_n_per_s": self._rate_sum / (6 * (self._count - 1))
                if self._count > 1 else 0.0,
                "rms_tau_n": math.sqrt(self._sq_sum / (6 * self._count)),
                "max_tau_n": self._max, "reaching_time_s": reach, "eso_peak": self._peak}

    def _fold(self) -> None:
        rows = self._buf[:self._n]
        self._n = 0
        rows = rows[np.isfinite(rows[:, 7:19]).all(axis=1)]
        if not len(rows):
            return
        t, tau, s, x3 = rows[:, 0], rows[:, 1:7], rows[:, 7:13], rows[:, 13:19]
        if self._prev is not None:
            t_all, tau_all = np.concatenate([[self._prev[0]], t]), np.vstack([self._prev[1:],
                                                                                tau])
        else:
            t_all, tau_all = t, tau
        if len(t_all) > 1:
            self._rate_sum += float((np.abs(np.diff(tau_all, axis=0))
                                     / np.diff(t_all)[:, None]).sum())
        self._sq_sum += float((tau * tau).sum())
        self._max = max(self._max, float(np.abs(tau).max()))
        for t0 in self.onsets:
            m = (t >= t0) & (t < t0 + PEAK_WINDOW_S)
            if m.any():
                self._peak = max(self._peak, float(np.abs(x3[m]).max()))
        if self._band is None:
            a0 = np.abs(s[0])
            self._band, self._timed = REACHING_FRACTION * a0, a0 >= REACHING_MIN_S0
        self._fold_reaching(t, s, self._band)
        self._prev = np.concatenate([[t[-1]], tau[-1]])
        self._count += len(t)

    def _fold_reaching(self, t: np.ndarray, s: np.ndarray, band: np.ndarray) -> None:
        """Fold rows (t, s) into the settle times; band: the per-axis reaching band."""
        m = t < self._t_end
        if not m.any():
            return
        t, a = t[m], np.abs(s[m])
        outside = np.where(band > 0, a >= band, a > 0)
        for i in range(6):
            idx = np.flatnonzero(outside[:, i])
            if idx.size:
                self._settled[i] = math.inf if idx[-1] == len(t) - 1 else t[idx[-1] + 1]
            elif self._first or self._settled[i] == math.inf:
                self._settled[i] = t[0]
        self._first = False
