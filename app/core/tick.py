"""One control period of the haptic device: `sense`, the controller, `act` (`period`).

    sense:  encoder lengths, F/T reading  -> checks -> FK (warm-started, the loop's
            Jacobian) -> hand wrench (tare, base frame) -> reference (admittance,
            a trajectory, or a hold) -> Jacobian at the pose
    (the controller: `app.core.sliding_mode.step`, or any `Controller`)
    act:    motion check -> leg-force limit | safe-state forces -> faults (6-7)
            -> f_d -> the forces the actuators deliver

f_d follows the dynamics as the thesis writes them (eq. 8: M Xddot + V + G +
f_d = J^T tau^f): it is a generalized force on the platform, not an actuator
command, so it is added after the faults as the leg forces J^-T (-f_d) that
exert it, and the faulty actuators do not scale it.

`period` runs the three for the compiled controllers (`app.core.sliding_mode`)
in one call; a controller written in Python runs between `sense` and `act`.
Everything a tick produces goes into one sample buffer (layout S_* below),
which `app.haptics.loop.HapticSample` reads. Safety trips are returned as codes
(TRIP_*) with their numbers in S_TRIP_INFO; the loop writes the messages.
"""

from __future__ import annotations

import math

import numpy as np

from app.core import admittance, faults, kinematics, linalg, safety, sliding_mode
from app.core.jit import kernel

# sample buffer layout
S_POSE = 0
S_ADM = 6                       # admittance out: X_d, rate, acceleration, clamp info (23)
S_REF_POSE, S_REF_VEL, S_REF_ACC = 6, 12, 18
S_CLAMP, S_CLAMP_INDEX, S_CLAMP_INFO = 24, 25, 26
S_HAND = 29
S_FEEDBACK = 35
S_TAU_CMD = 41
S_TAU_APPLIED = 47
S_RHO, S_BIAS, S_FAULTY = 53, 59, 65
S_WRENCH_SENSOR = 71
S_TRIP_INFO = 77                # 3 numbers whose meaning depends on the trip code
S_HANDLE_OFFSET = 80
S_SATURATED = 86
S_CONTROL = 92                  # the controller's output (app.core.sliding_mode OUT_*)
N_SAMPLE = S_CONTROL + sliding_mode.N_OUT

# loop state ls: pose, leg velocity (filtered), last leg lengths, lengths FK solved for
LS_POSE, LS_LEG_VEL, LS_LENGTHS, LS_FK_LENGTHS, LS_HAVE_FK, LS_HAVE_J, N_LS = (
    0, 6, 12, 18, 24, 25, 26)
# geo = [min length, max length, FK tolerance]
GEO_MIN, GEO_MAX, GEO_TOL = 0, 1, 2
# handle: [mass [kg], COM above the sensing point [m], gravity [m/s^2]], bias (6)
HW_MASS, HW_COM, HW_GRAVITY = 0, 1, 2
# how the reference is made
ADMITTANCE, TRAJECTORY, HOLD = 0, 1, 2
# trip codes
(TRIP_NONE, TRIP_NOT_FINITE, TRIP_STROKE, TRIP_FK, TRIP_VELOCITY_NOT_FINITE,
 TRIP_SPEED, TRIP_RATE) = range(7)
FK_MAX_ITER = 30
HOLD_ENDED = 256               # flag in act's result: the hold time ended this tick
CONTROLLED, CONTROL_FAILED = 1 << 12, 1 << 13   # flags in period's result


@kernel
def sense(a: np.ndarray, b: np.ndarray, geo: np.ndarray, home: np.ndarray, ls: np.ndarray,
          J: np.ndarray, ss: np.ndarray, handle: np.ndarray, bias: np.ndarray,
          adm_coef: np.ndarray, adm_limits: np.ndarray, adm_prm: np.ndarray,
          adm_state: np.ndarray, mode: int, read_ok: bool, t: float, dt: float,
          lengths: np.ndarray, wrench_sensor: np.ndarray, feedback: np.ndarray,
          ref_in: np.ndarray, buf: np.ndarray) -> int:
    """Measurement and reference of one tick into buf; returns a TRIP_* code.

    ref_in (18,): X_d, rate, acceleration for TRAJECTORY; X_d for HOLD.
    Updates the loop state ls and the Jacobian J (at the pose while LS_HAVE_J).
    """
    running = ss[safety.SS_CODE] == safety.RUNNING
    if read_ok:
        if not running:  # only the damped hold needs the legs' velocity
            for i in range(6):
                ls[LS_LEG_VEL + i] += 0.2 * ((lengths[i] - ls[LS_LENGTHS + i]) / dt
                                             - ls[LS_LEG_VEL + i])
        ls[LS_LENGTHS:LS_LENGTHS + 6] = lengths
    code = TRIP_NONE
    if running:
        code = _measure(a, b, geo, ls, J, lengths, wrench_sensor, buf)
        if code != TRIP_NONE:
            safety.trip(ss, t)
            running = False
    pose = ls[LS_POSE:LS_POSE + 6]
    buf[S_POSE:S_POSE + 6] = pose
    buf[S_WRENCH_SENSOR:S_WRENCH_SENSOR + 6] = wrench_sensor
    buf[S_FEEDBACK:S_FEEDBACK + 6] = feedback
    hand = buf[S_HAND:S_HAND + 6]
    hand[:] = 0.0
    if running:
        hand_wrench_base(handle, bias, wrench_sensor, pose, hand)
    buf[S_CLAMP] = admittance.NOT_CLAMPED
    if mode == HOLD:
        buf[S_REF_POSE:S_REF_POSE + 6] = ref_in[0:6]
        buf[S_REF_VEL:S_REF_ACC + 6] = 0.0
    elif running and mode == TRAJECTORY:
        buf[S_REF_POSE:S_REF_ACC + 6] = ref_in
    elif running:
        push = np.empty(6)
        for i in range(6):
            push[i] = hand[i] + feedback[i]
        admittance.step(adm_coef, adm_limits, home, adm_prm, a, b, adm_state, push,
                        buf[S_ADM:S_ADM + admittance.N_OUT])
    else:
        buf[S_REF_POSE:S_REF_POSE + 6] = pose
        buf[S_REF_VEL:S_REF_ACC + 6] = 0.0
    if running and ls[LS_HAVE_J] == 0.0:
        d = np.empty(6)
        kinematics.lengths_and_jacobian(a, b, pose, d, J)
        ls[LS_HAVE_J] = 1.0  # at this pose: the next tick's FK starts here
    for i in range(6):
        buf[S_HANDLE_OFFSET + i] = pose[i] - home[i]
    return code


@kernel
def _measure(a, b, geo, ls, J, lengths, wrench_sensor, buf) -> int:
    """Input checks and FK; the pose in ls, or the trip code (details in S_TRIP_INFO)."""
    for i in range(6):
        if not (math.isfinite(lengths[i]) and math.isfinite(wrench_sensor[i])):
            return TRIP_NOT_FINITE
    # FK converges onto the measured lengths, so the stroke check needs no pose.
    info = buf[S_TRIP_INFO:S_TRIP_INFO + 3]
    leg = kinematics.stroke_violation(lengths, geo[GEO_MIN], geo[GEO_MAX], info)
    if leg >= 0:
        buf[S_CLAMP_INDEX] = leg
        return TRIP_STROKE
    if ls[LS_HAVE_FK] != 0.0 and ls[LS_HAVE_J] != 0.0:
        same = True
        for i in range(6):
            if lengths[i] != ls[LS_FK_LENGTHS + i]:
                same = False
        if same:
            return TRIP_NONE  # the same encoder counts as last tick: same pose and Jacobian
    x = np.empty(6)
    Jg = np.empty((6, 6))
    for i in range(6):
        x[i] = ls[LS_POSE + i]
        for j in range(6):
            Jg[i, j] = J[i, j]
    if not kinematics.forward(a, b, lengths, x, Jg, ls[LS_HAVE_J] != 0.0, geo[GEO_TOL],
                              FK_MAX_ITER):
        return TRIP_FK
    ls[LS_POSE:LS_POSE + 6] = x
    ls[LS_FK_LENGTHS:LS_FK_LENGTHS + 6] = lengths
    ls[LS_HAVE_FK] = 1.0
    ls[LS_HAVE_J] = 0.0  # to be evaluated at the new pose
    return TRIP_NONE


@kernel
def handle_weight_sensor(handle: np.ndarray, R: np.ndarray, out: np.ndarray) -> None:
    """The handle's weight as the sensor reads it at rotation R (9,), sensor frame (6,):
    f = R^T [0, 0, -m g] with torque c x f, c = (0, 0, h) (the sensor is fixed to the
    platform with aligned axes)."""
    mg, h = handle[HW_MASS] * handle[HW_GRAVITY], handle[HW_COM]
    fx, fy, fz = -mg * R[6], -mg * R[7], -mg * R[8]
    out[0], out[1], out[2], out[3], out[4], out[5] = fx, fy, fz, -h * fy, h * fx, 0.0


@kernel
def hand_wrench_base(handle: np.ndarray, bias: np.ndarray, reading: np.ndarray,
                     pose: np.ndarray, out: np.ndarray) -> None:
    """The hand's wrench in the base frame (6,): R (reading - bias - the handle's weight)."""
    R = np.empty(9)
    kinematics.rotation_entries(pose[3], pose[4], pose[5], R)
    weight = np.empty(6)
    handle_weight_sensor(handle, R, weight)
    w = np.empty(6)
    for i in range(6):
        w[i] = reading[i] - bias[i] - weight[i]
    for r in range(3):
        out[r] = R[3 * r] * w[0] + R[3 * r + 1] * w[1] + R[3 * r + 2] * w[2]
        out[3 + r] = R[3 * r] * w[3] + R[3 * r + 1] * w[4] + R[3 * r + 2] * w[5]


@kernel
def act(saf_prm: np.ndarray, ss: np.ndarray, t: float, dt: float, controlled: bool,
        x2_hat: np.ndarray, tau_control: np.ndarray, fd: np.ndarray, J: np.ndarray,
        ls: np.ndarray, fault_legs: np.ndarray, fault_terms: np.ndarray,
        buf: np.ndarray) -> int:
    """Safety, faults and f_d after the controller; returns a TRIP_* code.

    controlled: the controller produced tau_control (6,) with velocity estimate
    x2_hat (6,) this tick; fd = [enabled, amplitude, omega]: f_d = amplitude
    sin(omega t) on each generalized axis. Bit 8 of the result (HOLD_ENDED) says
    the hold time ended this tick and forces went off.
    """
    code = TRIP_NONE
    if controlled and ss[safety.SS_CODE] == safety.RUNNING:
        motion = safety.check_motion(saf_prm, x2_hat, buf[S_TRIP_INFO:S_TRIP_INFO + 3])
        if motion != safety.MOTION_OK:
            safety.trip(ss, t)
            code = TRIP_VELOCITY_NOT_FINITE + motion - safety.MOTION_NOT_FINITE
    tau = buf[S_TAU_CMD:S_TAU_CMD + 6]
    applied = buf[S_TAU_APPLIED:S_TAU_APPLIED + 6]
    with_fd = False
    buf[S_SATURATED:S_SATURATED + 6] = 0.0
    if controlled and ss[safety.SS_CODE] == safety.RUNNING:
        tau[:] = tau_control
        safety.limit(saf_prm, ss, dt, tau, buf[S_SATURATED:S_SATURATED + 6])
        with_fd = fd[0] != 0.0
    elif safety.safe_forces(saf_prm, ss, t, ls[LS_LEG_VEL:LS_LEG_VEL + 6], tau):
        code |= HOLD_ENDED
    rho, bias = buf[S_RHO:S_RHO + 6], buf[S_BIAS:S_BIAS + 6]
    faulty = buf[S_FAULTY:S_FAULTY + 6]
    any_faulty = faults.state(fault_legs, fault_terms, t, rho, bias, faulty)
    if any_faulty and ss[safety.SS_CODE] != safety.OFF:
        faults.apply(rho, bias, faulty, tau, applied)
    else:
        applied[:] = tau
    if with_fd:
        f = np.empty(6)
        f[:] = -(fd[1] * math.sin(fd[2] * t))
        legs = np.empty(6)
        linalg.solve_transposed(J, f, legs, np.empty((6, 7)))
        for i in range(6):
            applied[i] = applied[i] + legs[i]
    return code



@kernel
def period(a: np.ndarray, b: np.ndarray, geo: np.ndarray, home: np.ndarray, ls: np.ndarray,
           J: np.ndarray, ss: np.ndarray, handle: np.ndarray, bias: np.ndarray,
           adm_coef: np.ndarray, adm_limits: np.ndarray, adm_prm: np.ndarray,
           adm_state: np.ndarray, mode: int, read_ok: bool, t: float, dt: float,
           lengths: np.ndarray, wrench_sensor: np.ndarray, feedback: np.ndarray,
           ref_in: np.ndarray, kinds: np.ndarray, ctl_prm: np.ndarray, H: np.ndarray,
           w: np.ndarray, cs: np.ndarray, model_prm: np.ndarray, Mc: np.ndarray, Gc: np.ndarray,
           saf_prm: np.ndarray, fd: np.ndarray, fault_legs: np.ndarray,
           fault_terms: np.ndarray, buf: np.ndarray) -> int:
    """`sense`, the sliding-mode controller and `act` of one tick.

    Returns sense's TRIP_* code in bits 0-7, act's in bits 16-23 (with its
    HOLD_ENDED flag shifted by 16), CONTROLLED (bit 12) when the controller ran and
    CONTROL_FAILED (bit 13) when its forces were not finite.
    """
    result = sense(a, b, geo, home, ls, J, ss, handle, bias, adm_coef, adm_limits, adm_prm,
                   adm_state, mode, read_ok, t, dt, lengths, wrench_sensor, feedback, ref_in,
                   buf)
    out = buf[S_CONTROL:S_CONTROL + sliding_mode.N_OUT]
    controlled = False
    if ss[safety.SS_CODE] == safety.RUNNING:
        code = sliding_mode.step(kinds, ctl_prm, H, w, cs, model_prm, Mc, Gc, dt,
                                 buf[S_POSE:S_POSE + 6], buf[S_REF_POSE:S_REF_POSE + 6],
                                 buf[S_REF_VEL:S_REF_VEL + 6], buf[S_REF_ACC:S_REF_ACC + 6], J,
                                 out)
        if code == sliding_mode.OK:
            controlled = True
            result |= CONTROLLED
        else:
            safety.trip(ss, t)
            result |= CONTROL_FAILED
    done = act(saf_prm, ss, t, dt, controlled,
               out[sliding_mode.OUT_X2:sliding_mode.OUT_X2 + 6],
               out[sliding_mode.OUT_TAU:sliding_mode.OUT_TAU + 6], fd, J, ls, fault_legs,
               fault_terms, buf)
    return result | (done << 16)
