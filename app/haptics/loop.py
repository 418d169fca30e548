"""The haptic tick: the unit every run is built from.

    read legs and F/T -> FK -> hand wrench (+ feedback) -> admittance -> controller
    -> safety -> actuator faults -> leg forces -> device

`HapticLoop.tick()` runs one control period and returns a `HapticSample`. It
never raises for what the device or the numbers do: FK failures, NaNs, the
pose leaving the workspace, overspeed and device errors trip the safety
supervisor (hold, then forces off) and are reported in the sample. Headless
runs call `tick()` as fast as they can; `run(..., pace=True)` keeps to the wall
clock. Deterministic given the device's seed and the operator.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from app.control.controllers import ControlOutput
from app.control.faults import NO_FAULTS, Disturbance, FaultSet, FaultState
from app.device import HapticDevice
from app.errors import HapticTeleopError
from app.haptics.admittance import Admittance, Reference
from app.haptics.safety import OFF, SafetySupervisor
from app.haptics.wrench import HandleWrench
from app.kinematics import KinematicsError, StewartGeometry

_ZERO6 = np.zeros(6)


@dataclass(frozen=True)
class HapticSample:
    """What one tick saw and did. Frames: base unless named; legs in index order 0..5."""

    t: float                      # loop time [s]
    pose: np.ndarray              # measured pose (FK of the leg lengths)
    reference: Reference          # admittance reference X_d, its rate and acceleration
    wrench_sensor: np.ndarray     # raw F/T reading, sensor frame [N, N m]
    wrench_hand: np.ndarray       # the hand's wrench after tare, base frame
    wrench_feedback: np.ndarray   # force feedback added to the admittance input
    control: ControlOutput | None
    tau_command: np.ndarray       # leg forces after the safety limits [N]
    tau_applied: np.ndarray       # what the (faulty) actuators deliver [N]
    faults: FaultState
    safety_state: str             # running | holding | off
    safety_reason: str | None
    overload: bool                # the F/T sensor flagged an overload
    handle_offset: np.ndarray     # measured pose - home: where the handle is [m, rad]

    @property
    def tracking_error(self) -> np.ndarray:
        """Admittance reference - measured pose (6,)."""
        return self.reference.pose - self.pose


class HapticLoop:
    """One haptic device under admittance control with a fault-tolerant inner loop.

    operator: an `app.haptics.operators` model pushing a simulated handle, or None.
    """

    def __init__(self, device: HapticDevice, geometry: StewartGeometry, controller,
                 admittance: Admittance, handle_wrench: HandleWrench,
                 faults: FaultSet = NO_FAULTS, disturbance: Disturbance | None = None,
                 operator=None, safety: SafetySupervisor | None = None,
                 settle_time: float = 0.3, tare_time: float = 0.1) -> None:
        self.device, self.geometry, self.controller = device, geometry, controller
        self.admittance, self.handle_wrench = admittance, handle_wrench
        self.faults = faults
        self.disturbance = disturbance or Disturbance(enabled=False)
        self.operator = operator
        self.safety = safety or SafetySupervisor()
        self.settle_time, self.tare_time = settle_time, tare_time
        self.dt = device.period
        self.t = 0.0
        self.ticks = 0
        self.feedback_enabled = True
        self.last: HapticSample | None = None
        self._pose = geometry.home.copy()
        self._velocity = np.zeros(6)
        self._lengths = None
        self._leg_velocity = np.zeros(6)
        self._jacobian = None
        self._fk_lengths: list[float] | None = None  # the lengths the pose was solved for
        self.hand_wrench_applied = _ZERO6  # what the simulated hand pushed with last tick

    # -- start ------------------------------------------------------------------
    def reset(self, pose=None) -> None:
        """Rest at `pose` (default home), hold it while the observers settle, tare, t = 0.

        The tare needs the handle untouched, so the operator waits until it is done.
        """
        self.device.reset(pose)
        self.safety.reset()
        self.admittance.reset()
        self._lengths = self.device.read_leg_lengths()
        try:
            self._pose = self.geometry.forward(self._lengths, guess=pose)
        except KinematicsError as exc:
            self.safety.trip(0.0, f"forward kinematics failed at reset: {exc}")
        self.controller.reset(self._pose)
        self._velocity = np.zeros(6)
        hold = self.geometry.home if pose is None else np.asarray(pose, float)
        n_settle = int(round(self.settle_time / self.dt))
        n_tare = int(round(self.tare_time / self.dt))
        readings = []
        operator, self.operator = self.operator, None
        faults, self.faults = self.faults, NO_FAULTS
        try:
            for k in range(n_settle + n_tare):
                self._tick(hold_at=hold)
                if k >= n_settle:
                    readings.append(self.last.wrench_sensor)
        finally:
            self.operator, self.faults = operator, faults
        if readings:
            self.handle_wrench.tare(np.array(readings), self._pose)
        self.admittance.reset()
        self.t = 0.0
        self.ticks = 0

    # -- one period -------------------------------------------------------------
    def tick(self, feedback_base: np.ndarray | None = None) -> HapticSample:
        """One control period; `feedback_base` (6,) joins the hand's wrench at the admittance."""
        sample = self._tick(feedback_base=feedback_base)
        self.t += self.dt
        self.ticks += 1
        return sample

    def _tick(self, feedback_base=None, hold_at=None) -> HapticSample:
        t, dt, safety = self.t, self.dt, self.safety
        control = None
        wrench_sensor, overload = _ZERO6, False
        try:
            lengths = self.device.read_leg_lengths()
            reading = self.device.read_wrench()
            wrench_sensor, overload = reading.wrench_sensor, reading.any_overload
            if not safety.running:  # only the damped hold needs the legs' velocity
                self._leg_velocity += 0.2 * ((lengths - self._lengths) / dt
                                             - self._leg_velocity)
            self._lengths = lengths
        except HapticTeleopError as exc:
            safety.trip(t, f"device read failed: {exc}")
            lengths = self._lengths
        if safety.running:
            reason = self._measure(lengths, wrench_sensor)
            if reason:
                safety.trip(t, reason)
        pose = self._pose
        feedback = _ZERO6 if feedback_base is None or not self.feedback_enabled else feedback_base
        hand = _ZERO6
        if safety.running:
            hand = self.handle_wrench.hand_wrench_base(wrench_sensor, pose)
        if hold_at is not None:
            ref = Reference(hold_at, _ZERO6, _ZERO6)
        elif safety.running:
            ref = self.admittance.step(hand + feedback)
        else:
            ref = Reference(pose, _ZERO6, _ZERO6)
        if safety.running:
            try:
                J = self._jacobian
                if J is None:
                    _, J = self.geometry.lengths_and_jacobian(pose)
                    self._jacobian = J  # at this pose: the next tick's FK starts here
                control = self.controller.step(dt, pose, ref.pose, ref.velocity,
                                               ref.acceleration, J)
                self._velocity = control.x2_hat
                reason = safety.check_motion(control.x2_hat.tolist())
                if reason:
                    safety.trip(t, reason)
            except HapticTeleopError as exc:
                safety.trip(t, f"controller failed: {exc}")
        if safety.running and control is not None:
            tau, _ = safety.limit(dt, control.tau)
            if self.disturbance.enabled:
                tau = tau + np.linalg.solve(J.T, -self.disturbance.generalized(t))
        else:
            tau = safety.safe_forces(t, self._leg_velocity)
        fault_state = self.faults.state(t)
        applied = tau
        if safety.state != OFF and any(fault_state.faulty):
            applied = (1.0 - fault_state.rho) * tau + fault_state.bias
        self._actuate(t, applied)
        sample = HapticSample(t, pose, ref, wrench_sensor, hand, feedback, control, tau, applied,
                              fault_state, safety.state, safety.last_reason, overload,
                              pose - self.geometry.home)
        self.last = sample
        return sample

    def _measure(self, lengths, wrench_sensor) -> str | None:
        """FK and the input checks; updates the pose, or returns why it cannot."""
        values = lengths.tolist()
        if not math.isfinite(sum(values) + sum(wrench_sensor.tolist())):
            return "non-finite leg length or F/T reading (NaN)"
        # FK converges onto the measured lengths, so the stroke check needs no pose.
        reason = self.geometry.stroke_violation(values)
        if reason:
            return f"platform left the workspace: {reason}"
        if values == self._fk_lengths and self._jacobian is not None:
            return None  # the same encoder counts as last tick: the same pose and Jacobian
        try:
            self._pose = self.geometry.forward(lengths, guess=self._pose, tol=1e-10,
                                               guess_jacobian=self._jacobian)
        except KinematicsError as exc:
            return str(exc)
        self._fk_lengths = values
        self._jacobian = None  # to be evaluated at the new pose
        return None

    def _actuate(self, t: float, tau: np.ndarray) -> None:
        device = self.device
        try:
            if self.safety.state == OFF:
                device.forces_off()
            else:
                device.command_leg_forces(tau)
            if device.supports_virtual_hand:
                wrench = None
                if self.operator is not None:
                    offset = self._pose - self.geometry.home
                    wrench = self.operator.hand_wrench(t, offset, self._velocity)
                w = _ZERO6 if wrench is None else wrench
                if not math.isfinite(sum(w.tolist())):
                    w = _ZERO6
                device.apply_handle_wrench(w)
                self.hand_wrench_applied = w
            device.step()
        except (HapticTeleopError, RuntimeError) as exc:
            self.safety.trip(t, f"device failed: {exc}")
            with contextlib.suppress(HapticTeleopError, RuntimeError):
                device.forces_off()

    # -- runs -------------------------------------------------------------------
    def run(self, duration: float, pace: bool = False,
            on_sample: Callable[[HapticSample], None] | None = None) -> None:
        """Tick for `duration` [s] of loop time, as fast as possible or paced to the clock."""
        n = int(round(duration / self.dt))
        start = time.perf_counter()
        for k in range(n):
            sample = self.tick()
            if on_sample is not None:
                on_sample(sample)
            if pace:
                delay = start + (k + 1) * self.dt - time.perf_counter()
                if delay > 0:
                    time.sleep(delay)

