"""Closed-loop tracking runs: a controller driving a device along a reference.

`run_tracking` drives the one haptic tick (`app.haptics.loop`) with a reference
trajectory instead of the admittance: the reproduction of Tables 2 and 4 runs
the same measurement, controller, safety, faults and f_d as the haptic device.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.control.controllers import Controller
from app.control.faults import NO_FAULTS, Disturbance, FaultSet
from app.control.metrics import signal_metrics
from app.devices.haptic_device import HapticDevice
from app.haptics.safety import SafetySupervisor
from app.model.kinematics import StewartGeometry
from app.model.wrench import HandleWrench

Trajectory = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]

AXES = ("x", "y", "z", "roll", "pitch", "yaw")

_W = 0.2 * math.pi
_AMP = np.array([0.02, 0.02, 0.02, math.pi / 36, math.pi / 60, math.pi / 45])


def eq38(t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reference (eq. 38): X_d, dX_d/dt, d2X_d/dt2 (6,) at time t [s].

    X_d = [0.02 sin(wt), 0.02 cos(wt), 0.26 + 0.02 sin(wt), (pi/36, pi/60, pi/45) sin(wt)],
    w = 0.2 pi rad/s.
    """
    sn, cs = math.sin(_W * t), math.cos(_W * t)
    x = _AMP * sn
    v = _AMP * (_W * cs)
    a = _AMP * (-_W * _W * sn)
    x[1], v[1], a[1] = 0.02 * cs, -0.02 * _W * sn, -0.02 * _W * _W * cs
    x[2] += 0.26
    return x, v, a


@dataclass(frozen=True)
class TrackingResult:
    """Time series of a run, sampled every control period (n samples).

    t (n,) [s]; x_d (n, 6) reference; x_measured (n, 6) pose by FK of the measured
    legs; x_true (n, 6) the plant's true pose (= x_measured without a simulator, then
    has_truth is False);
    tau_command (n, 6) controller leg forces [N]; tau_applied (n, 6) after faults
    and f_d [N]; s, x2_hat, x3_hat (n, 6); accel_command (n, 6) the observer
    input u = M_o^-1 (F - V_o - G_o); saturated (n,) any leg clipped.
    """

    controller: str
    t: np.ndarray
    x_d: np.ndarray
    x_measured: np.ndarray
    x_true: np.ndarray
    has_truth: bool
    tau_command: np.ndarray
    tau_applied: np.ndarray
    s: np.ndarray
    x2_hat: np.ndarray
    x3_hat: np.ndarray
    accel_command: np.ndarray
    saturated: np.ndarray
    outcome: str = "ok"   # or "safe-stop: REASON at T s" when the safety supervisor tripped

    @property
    def error(self) -> np.ndarray:
        """e = X_d - X_true (n, 6)."""
        return self.x_d - self.x_true

    def mae(self, t0: float = -math.inf, t1: float = math.inf) -> dict[str, float]:
        """Mean absolute error (eq. 40) per axis over t0 <= t < t1."""
        m = (self.t >= t0) & (self.t < t1)
        return dict(zip(AXES, np.abs(self.error[m]).mean(axis=0).tolist()))

    def peak_error(self, t0: float = -math.inf, t1: float = math.inf) -> dict[str, float]:
        m = (self.t >= t0) & (self.t < t1)
        return dict(zip(AXES, np.abs(self.error[m]).max(axis=0).tolist()))

    def metrics(self, fault_onsets: tuple[float, ...] = ()) -> dict[str, float]:
        """The figures of `METRIC_KEYS` of this run (`app.control.metrics.signal_metrics`).

        fault_onsets: times [s] after which eso_peak looks for the observer's peak
        (e.g. `onsets_of(faults)`); the first one ends the reaching-time window;
        empty gives eso_peak = 0.0 and times the reaching over the whole run.
        """
        return signal_metrics(self.t, self.tau_command, self.s, self.x3_hat, fault_onsets)

    def true_lumped_disturbance(self) -> np.ndarray:
        """x3 of eq. 10 (n, 6): true acceleration minus the observer input u.

        u_k acts over [t_k, t_k+1], so the true acceleration is the second difference
        of the true pose centred on that interval, (X_k+2 - 2 X_k+1 + X_k) / dt^2
        (the last two samples repeat the one before).
        """
        dt = float(self.t[1] - self.t[0])
        x = self.x_true
        acc = (x[2:] - 2.0 * x[1:-1] + x[:-2]) / dt**2
        acc = np.vstack([acc, acc[-1:], acc[-1:]])
        return acc - self.accel_command


def run_tracking(device: HapticDevice, controller: Controller, geometry: StewartGeometry,
                 duration: float, faults: FaultSet = NO_FAULTS,
                 disturbance: Disturbance | None = None, reference: Trajectory = eq38,
                 start_pose=None, progress: Callable[[float], None] | None = None,
                 progress_every: float = 1.0, safety: SafetySupervisor | None = None,
                 handle_wrench: HandleWrench | None = None) -> TrackingResult:
    """Drive `device` with `controller` along `reference` for `duration` [s].

    The haptic tick (`app.haptics.loop.HapticLoop`) with the trajectory in place of
    the admittance, no settling and no tare: device reset to rest at `start_pose`
    (default home), FK of the encoders, the controller, the safety limits, the
    faults, f_d, the device step. geometry: for FK and the Jacobian; progress(t) is
    called every `progress_every` seconds of simulated time. The plant's true pose
    is recorded before each step when the device knows it (`HapticDevice.true_pose`).
    """
    from app.haptics.loop import HapticLoop

    loop = HapticLoop(device, geometry, controller, None,
                      handle_wrench or HandleWrench(0.0, 0.0), faults=faults,
                      disturbance=disturbance, safety=safety, settle_time=0.0, tare_time=0.0,
                      trajectory=reference)
    loop.reset(start_pose)
    dt = device.period
    n = int(round(duration / dt))
    has_truth = device.true_pose() is not None
    rec = {k: np.empty((n, 6)) for k in ("x_d", "x_m", "x_t", "tau_c", "tau_a", "s",
                                         "x2", "x3", "u")}
    sat = np.zeros(n, dtype=bool)
    next_report = 0.0
    for k in range(n):
        t = k * dt
        if progress is not None and t >= next_report:
            progress(t)
            next_report += progress_every
        x_true = device.true_pose() if has_truth else None
        sample = loop.tick()
        rec["x_d"][k] = sample.reference.pose
        rec["x_m"][k] = sample.pose
        rec["x_t"][k] = sample.pose if x_true is None else x_true
        rec["tau_c"][k] = sample.tau_command
        rec["tau_a"][k] = sample.tau_applied
        control = sample.control
        if control is None:  # tripped: the safe state holds, then lets go
            rec["s"][k] = rec["x2"][k] = rec["x3"][k] = rec["u"][k] = np.nan
        else:
            rec["s"][k] = control.s
            rec["x2"][k] = control.x2_hat
            rec["x3"][k] = control.x3_hat
            rec["u"][k] = controller.acceleration_command
            sat[k] = control.any_saturated
    if progress is not None:
        progress(duration)
    events = loop.safety.events
    outcome = "ok" if not events else f"safe-stop: {events[0].reason} at {events[0].time:.2f} s"
    return TrackingResult(controller.display_name, np.arange(n) * dt, rec["x_d"], rec["x_m"],
                          rec["x_t"], has_truth, rec["tau_c"], rec["tau_a"],
                          rec["s"], rec["x2"], rec["x3"], rec["u"], sat, outcome)
