"""The haptic tick: the one control period every run is built from.

    read legs and F/T -> checks -> FK -> hand wrench (+ feedback) -> reference
    (admittance, or a trajectory) -> controller -> safety -> faults -> f_d
    -> leg forces -> device

The numeric path is compiled (`app.core.tick.sense`, the controller's kernel,
`app.core.tick.act`); this class does the device I/O, the operator's hand and
the words of the safety events. `HapticLoop.tick()` runs one control period
and returns a `HapticSample`. It never raises for what the device or the
numbers do: FK failures, NaNs, the pose leaving the workspace, overspeed and
device errors trip the safety supervisor (hold, then forces off) and are
reported in the sample. Headless runs call `tick()` as fast as they can;
`run(..., pace=True)` keeps to the wall clock. Deterministic given the
device's seed and the operator.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Callable

import numpy as np

from app.control.controllers import (
    Controller,
    ControlOutput,
    SlidingModeController,
    not_finite_message,
    output_from,
)
from app.control.faults import NO_FAULTS, Disturbance, FaultSet, FaultState
from app.core import sliding_mode as sm
from app.core import tick as core
from app.core.arrays import f64
from app.core.jit import announce_compilation
from app.core.safety import OFF as OFF_CODE
from app.devices.haptic_device import HapticDevice
from app.errors import HapticTeleopError
from app.haptics.admittance import Admittance, Reference
from app.haptics.operators import Operator
from app.haptics.safety import SafetyState, SafetySupervisor, motion_message
from app.model.kinematics import KinematicsError, StewartGeometry, fk_failure, stroke_message
from app.model.wrench import HandleWrench

_ZERO6 = np.zeros(6)
_ZERO6.setflags(write=False)
FK_TOLERANCE = 1e-10  # [m] on every leg-length residual, each tick

# A reference trajectory: t [s] -> (X_d, dX_d/dt, d2X_d/dt2), each (6,).
Trajectory = Callable[[float], tuple[np.ndarray, np.ndarray, np.ndarray]]
_S_CONTROL = core.S_CONTROL
_X2 = slice(_S_CONTROL + sm.OUT_X2, _S_CONTROL + sm.OUT_X2 + 6)
_TAU = slice(_S_CONTROL + sm.OUT_TAU, _S_CONTROL + sm.OUT_TAU + 6)
_APPLIED = slice(core.S_TAU_APPLIED, core.S_TAU_APPLIED + 6)
_OFFSET = slice(core.S_HANDLE_OFFSET, core.S_HANDLE_OFFSET + 6)


class HapticSample:
    """What one tick saw and did. Frames: base unless named; legs in index order 0..5.

    t: loop time [s]; pose: measured pose (FK of the leg lengths); reference: X_d,
    its rate and acceleration; wrench_sensor: raw F/T reading, sensor frame [N, N m];
    wrench_hand: the hand's wrench after tare, base frame; wrench_feedback: force
    feedback added to the admittance input; control: the controller's output (None
    when it did not run); tau_command: leg forces after the safety limits [N];
    tau_applied: what the (faulty) actuators deliver, plus f_d's leg forces [N];
    faults; safety_state: running | holding | off; overload: the F/T sensor flagged
    an overload; handle_offset: measured pose - home [m, rad]. The arrays are views
    of one buffer the tick wrote; a sample is never written again.
    """

    __slots__ = ("t", "_b", "safety_state", "safety_reason", "overload", "_controlled",
                 "_clamped", "_control")

    def __init__(self, t: float, buffer: np.ndarray, safety_state: SafetyState,
                 safety_reason: str | None, overload: bool, controlled: bool,
                 clamped: str | None) -> None:
        self.t, self._b = t, buffer
        self.safety_state, self.safety_reason, self.overload = (safety_state, safety_reason,
                                                                overload)
        self._controlled, self._clamped = controlled, clamped
        self._control: ControlOutput | None = None

    def _v(self, start: int) -> np.ndarray:
        return self._b[start:start + 6]

    pose = property(lambda self: self._v(core.S_POSE))
    wrench_sensor = property(lambda self: self._v(core.S_WRENCH_SENSOR))
    wrench_hand = property(lambda self: self._v(core.S_HAND))
    wrench_feedback = property(lambda self: self._v(core.S_FEEDBACK))
    tau_command = property(lambda self: self._v(core.S_TAU_CMD))
    tau_applied = property(lambda self: self._v(core.S_TAU_APPLIED))
    handle_offset = property(lambda self: self._v(core.S_HANDLE_OFFSET))

    @property
    def reference(self) -> Reference:
        return Reference(self._v(core.S_REF_POSE), self._v(core.S_REF_VEL),
                         self._v(core.S_REF_ACC), self._clamped)

    @property
    def control(self) -> ControlOutput | None:
        if self._control is None and self._controlled:
            self._control = output_from(self._b[_S_CONTROL:])
        return self._control

    @property
    def faults(self) -> FaultState:
        return FaultState(self.t, self._v(core.S_RHO), self._v(core.S_BIAS),
                          tuple(bool(f) for f in self._v(core.S_FAULTY)))

    @property
    def tracking_error(self) -> np.ndarray:
        """Reference - measured pose (6,)."""
        return self._v(core.S_REF_POSE) - self._v(core.S_POSE)


class HapticLoop:
    """One haptic device under admittance control with a fault-tolerant inner loop.

    operator: an `Operator` pushing a simulated handle, or None.
    trajectory: when given, the reference comes from it instead of the admittance
    (the reproduction's tracking runs; `app.haptics.tracking`).
    """

    def __init__(self, device: HapticDevice, geometry: StewartGeometry, controller: Controller,
                 admittance: Admittance | None, handle_wrench: HandleWrench,
                 faults: FaultSet = NO_FAULTS, disturbance: Disturbance | None = None,
                 operator: Operator | None = None, safety: SafetySupervisor | None = None,
                 settle_time: float = 0.3, tare_time: float = 0.1,
                 trajectory: Trajectory | None = None) -> None:
        announce_compilation()
        self.device, self.geometry, self.controller = device, geometry, controller
        self.admittance, self.handle_wrench = admittance, handle_wrench
        self.faults = faults
        self.disturbance = disturbance or Disturbance(enabled=False)
        self.operator = operator
        self.safety = safety or SafetySupervisor()
        self.settle_time, self.tare_time = settle_time, tare_time
        self.trajectory = trajectory
        self.dt = device.period
        self.t = 0.0
        self.ticks = 0
        self.feedback_enabled = True
        self.last: HapticSample | None = None
        self.hand_wrench_applied: np.ndarray = _ZERO6  # what the simulated hand pushed with
        self.ls = np.zeros(core.N_LS)                # pose, leg velocity, lengths, FK lengths
        self.ls[core.LS_POSE:core.LS_POSE + 6] = geometry.home
        self.J = np.zeros((6, 6))                    # Jacobian at the pose while LS_HAVE_J
        self._geo = np.array([geometry.min_length, geometry.max_length, FK_TOLERANCE])
        self._home = np.array(geometry.home)
        self._ref_in = np.zeros(18)
        self._velocity = np.zeros(6)                 # x2_hat: the handle's velocity
        self._handle = handle_wrench.packed()
        self._static = (geometry.a, geometry.b, self._geo, self._home)
        self._admittance_arrays: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray] = (
            (admittance.coef, admittance.limits, admittance.prm,
             admittance.state) if admittance is not None else
            (np.zeros((6, 10)), np.zeros(6), np.zeros(4), np.zeros(20)))
        self._virtual_hand = device.supports_virtual_hand

    @property
    def disturbance(self) -> Disturbance:
        return self._disturbance

    @disturbance.setter
    def disturbance(self, value: Disturbance) -> None:
        self._disturbance = value
        self._fd = np.array([1.0 if value.enabled else 0.0, value.amplitude, value.omega])

    @property
    def pose(self) -> np.ndarray:
        """The measured pose of the last tick (6,)."""
        return self.ls[core.LS_POSE:core.LS_POSE + 6].copy()

    # -- start ------------------------------------------------------------------
    def reset(self, pose: np.ndarray | None = None) -> None:
        """Rest at `pose` (default home), hold it while the observers settle, tare, t = 0.

        The tare needs the handle untouched, so the operator waits until it is done.
        """
        self.device.reset(pose)
        self.safety.reset()
        if self.admittance is not None:
            self.admittance.reset()
        lengths = self.device.read_leg_lengths()
        self.ls[core.LS_LENGTHS:core.LS_LENGTHS + 6] = lengths
        try:
            self.ls[core.LS_POSE:core.LS_POSE + 6] = self.geometry.forward(lengths, guess=pose)
        except KinematicsError as exc:
            self.safety.trip(0.0, f"forward kinematics failed at reset: {exc}")
        self.controller.reset(self.pose)
        self._velocity = np.zeros(6)
        hold = self.geometry.home if pose is None else np.asarray(pose, float)
        n_settle = int(round(self.settle_time / self.dt))
        n_tare = int(round(self.tare_time / self.dt))
        readings = []
        operator, self.operator = self.operator, None
        faults, self.faults = self.faults, NO_FAULTS
        try:
            for k in range(n_settle + n_tare):
                sample = self._tick(hold_at=hold)
                if k >= n_settle:
                    readings.append(sample.wrench_sensor)
        finally:
            self.operator, self.faults = operator, faults
        if readings:
            self.handle_wrench.tare(np.array(readings), self.pose)
        if self.admittance is not None:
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

    def _tick(self, feedback_base: np.ndarray | None = None,
              hold_at: np.ndarray | None = None) -> HapticSample:
        t, dt, safety = self.t, self.dt, self.safety
        buf = np.empty(core.N_SAMPLE)
        wrench, overload, read_ok = _ZERO6, False, True
        try:
            lengths = f64(self.device.read_leg_lengths())
            reading = self.device.read_wrench()
            wrench, overload = f64(reading.wrench_sensor), reading.any_overload
        except HapticTeleopError as exc:
            safety.trip(t, f"device read failed: {exc}")
            lengths = self.ls[core.LS_LENGTHS:core.LS_LENGTHS + 6].copy()
            wrench, read_ok = _ZERO6, False
        feedback = _ZERO6 if feedback_base is None or not self.feedback_enabled else f64(
            feedback_base)
        sense_args = (*self._static, self.ls, self.J, safety.ss, self._handle,
                      self.handle_wrench.bias, *self._admittance_arrays,
                      self._reference_mode(t, hold_at), read_ok, t, dt, lengths, wrench, feedback,
                      self._ref_in)
        act_args = (safety.prm, self._fd, *self.faults.packed, buf)
        controller = self.controller
        if isinstance(controller, SlidingModeController):  # compiled: one call for the period
            result = core.period(*sense_args, *controller.kernel_arrays(dt), *act_args)
            controlled = bool(result & core.CONTROLLED)
            if result & core.CONTROL_FAILED:
                safety.tripped(t, f"controller failed: {not_finite_message(buf[:6])}")
            trip, done = result & 0xFF, result >> 16
        else:
            trip = core.sense(*sense_args, buf)
            controlled = safety.running and self._control(t, dt, buf)
            done = core.act(safety.prm, safety.ss, t, dt, controlled, buf[_X2], buf[_TAU],
                            self._fd, self.J, self.ls, *self.faults.packed, buf)
        if trip:
            safety.tripped(t, self._trip_message(trip, buf, lengths))
        if done & core.HOLD_ENDED:
            safety.hold_ended(t)
        if done & 0xFF:
            safety.tripped(t, self._trip_message(done & 0xFF, buf, lengths))
        if controlled:
            self._velocity = buf[_X2]
        self._actuate(t, buf)
        clamped = None
        if buf[core.S_CLAMP] != 0.0 and self.admittance is not None:
            clamped = self.admittance.clamp_message(buf[core.S_CLAMP:core.S_CLAMP + 5])
        sample = HapticSample(t, buf, safety.state, safety.last_reason, overload, controlled,
                              clamped)
        self.last = sample
        return sample

    def _reference_mode(self, t: float, hold_at: np.ndarray | None) -> int:
        if hold_at is not None:
            self._ref_in[:6] = hold_at
            return core.HOLD
        if self.trajectory is not None:
            xd, vd, ad = self.trajectory(t)
            self._ref_in[:6], self._ref_in[6:12], self._ref_in[12:] = xd, vd, ad
            return core.TRAJECTORY
        return core.ADMITTANCE

    def _control(self, t: float, dt: float, buf: np.ndarray) -> bool:
        """A Python controller's step into buf; False (and a trip) when it cannot compute."""
        b = buf
        try:
            out = self.controller.step(dt, b[core.S_POSE:core.S_POSE + 6],
                                       b[core.S_REF_POSE:core.S_REF_POSE + 6],
                                       b[core.S_REF_VEL:core.S_REF_VEL + 6],
                                       b[core.S_REF_ACC:core.S_REF_ACC + 6], self.J.copy())
        except HapticTeleopError as exc:
            self.safety.trip(t, f"controller failed: {exc}")
            return False
        _write_output(out, buf[_S_CONTROL:])
        return True

    def _trip_message(self, code: int, buf: np.ndarray, lengths: np.ndarray) -> str:
        info = buf[core.S_TRIP_INFO:core.S_TRIP_INFO + 3]
        if code == core.TRIP_NOT_FINITE:
            return "non-finite leg length or F/T reading (NaN)"
        if code == core.TRIP_STROKE:
            leg = int(buf[core.S_CLAMP_INDEX])
            return f"platform left the workspace: {stroke_message(leg, info)}"
        if code == core.TRIP_FK:
            return fk_failure(lengths)
        motion = code - core.TRIP_VELOCITY_NOT_FINITE + 1  # app.core.safety MOTION_*
        return motion_message(motion, float(info[0]), self.safety.config) or f"trip {code}"

    def _actuate(self, t: float, buf: np.ndarray) -> None:
        device = self.device
        try:
            if self.safety.ss[0] == OFF_CODE:
                device.forces_off()
            else:
                device.command_leg_forces(buf[_APPLIED])
            if self._virtual_hand:
                wrench = None
                if self.operator is not None:
                    wrench = self.operator.hand_wrench(t, buf[_OFFSET], self._velocity)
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


def _write_output(c: ControlOutput, out: np.ndarray) -> None:
    """A Python controller's output into the sample buffer (`app.core.sliding_mode` OUT_*)."""
    out[sm.OUT_F:sm.OUT_F + 6] = c.F
    out[sm.OUT_TAU:sm.OUT_TAU + 6] = c.tau
    out[sm.OUT_S:sm.OUT_S + 6] = c.s
    out[sm.OUT_X2:sm.OUT_X2 + 6] = c.x2_hat
    out[sm.OUT_X3:sm.OUT_X3 + 6] = c.x3_hat
    out[sm.OUT_SAT:sm.OUT_SAT + 6] = c.saturated
