"""Kernels of the safety supervisor: force limit, motion check, the safe state.

State ss = [code (RUNNING | HOLDING | OFF), trip time [s], tau_hold (6) [N]];
prm = [max leg force [N], max linear speed [m/s], max Euler rate [rad/s],
hold time [s], hold damping [N s/m], hold-force average time constant [s]].
Running, leg forces are clipped to the limit and averaged into tau_hold (the
weight the controller had learned). After a trip the legs are held with
tau_i = tau_hold,i - c dl_i/dt for the hold time, then forces go off.
`app.haptics.safety.SafetySupervisor` is the facade and writes the messages.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.jit import kernel

RUNNING, HOLDING, OFF = 0, 1, 2
SS_CODE, SS_T_TRIP, SS_TAU_HOLD, N_SS = 0, 1, 2, 8
(PRM_MAX_FORCE, PRM_MAX_SPEED, PRM_MAX_RATE, PRM_HOLD_TIME, PRM_HOLD_DAMPING,
 PRM_HOLD_AVERAGE, N_PRM) = range(7)
MOTION_OK, MOTION_NOT_FINITE, MOTION_LINEAR, MOTION_ANGULAR = 0, 1, 2, 3
_BIG = 1.7976931348623157e308  # what numpy's nan_to_num makes of inf


@kernel
def trip(ss: np.ndarray, t: float) -> bool:
    """Go to the safe state at time t [s]; False when already there."""
    if ss[SS_CODE] != RUNNING:
        return False
    ss[SS_CODE] = HOLDING
    ss[SS_T_TRIP] = t
    return True


@kernel
def check_motion(prm: np.ndarray, velocity: np.ndarray, info: np.ndarray) -> int:
    """MOTION_OK, or why the velocity estimate (6,) is unsafe (its size in info[0])."""
    for i in range(6):
        if not math.isfinite(velocity[i]):
            return MOTION_NOT_FINITE
    lin = math.sqrt(velocity[0] * velocity[0] + velocity[1] * velocity[1]
                    + velocity[2] * velocity[2])
    if lin > prm[PRM_MAX_SPEED]:
        info[0] = lin
        return MOTION_LINEAR
    ang = max(abs(velocity[3]), abs(velocity[4]), abs(velocity[5]))
    if ang > prm[PRM_MAX_RATE]:
        info[0] = ang
        return MOTION_ANGULAR
    return MOTION_OK


@kernel
def limit(prm: np.ndarray, ss: np.ndarray, dt: float, tau: np.ndarray,
          saturated: np.ndarray) -> None:
    """Clip tau (6,) in place to the leg-force limit (1.0 in saturated per clipped leg)
    and learn the hold forces from it."""
    lim = prm[PRM_MAX_FORCE]
    for i in range(6):
        saturated[i] = 1.0 if abs(tau[i]) > lim else 0.0
        tau[i] = min(max(tau[i], -lim), lim)
    a = min(1.0, dt / prm[PRM_HOLD_AVERAGE])
    for i in range(6):
        ss[SS_TAU_HOLD + i] += a * (tau[i] - ss[SS_TAU_HOLD + i])


@kernel
def safe_forces(prm: np.ndarray, ss: np.ndarray, t: float, leg_velocity: np.ndarray,
                tau: np.ndarray) -> bool:
    """Leg forces of the safe state at time t into tau (6,); True when the hold ended now."""
    ended = False
    if ss[SS_CODE] == HOLDING and t - ss[SS_T_TRIP] >= prm[PRM_HOLD_TIME]:
        ss[SS_CODE] = OFF
        ended = True
    if ss[SS_CODE] == OFF:
        tau[:] = 0.0
        return ended
    lim = prm[PRM_MAX_FORCE]
    for i in range(6):
        v = _finite(leg_velocity[i])
        tau[i] = min(max(_finite(ss[SS_TAU_HOLD + i] - prm[PRM_HOLD_DAMPING] * v), -lim), lim)
    return ended


@kernel
def _finite(x: float) -> float:
    if x != x:
        return 0.0
    if x == math.inf:
        return _BIG
    if x == -math.inf:
        return -_BIG
    return x
