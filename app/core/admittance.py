"""Kernel of the admittance model (thesis eq. 43-44): hand wrench in, reference out.

Per axis i, M_i x_r'' + B_i x_r' + K_i x_r = w_i and X_d = home + x_r,
discretized exactly for a wrench held over the period: [x, v]_k+1 =
Ad [x, v]_k + Bd w. `app.haptics.admittance` computes Ad, Bd once and packs
coef (6, 10) = [Ad00, Ad01, Ad10, Ad11, Bd0, Bd1, B, K, M, enabled] per axis.

The reference is kept inside the legs' stroke less a margin: a step that would
leave it is clamped at the boundary (bisection on the segment from the last
reference), and its velocity and acceleration are zeroed. Since a leg's length
changes by at most |dp|_1 + r_b |dtheta|_1 (r_b: the largest platform-joint
radius), a reference that moved less than the margin stored at the last full
check needs no inverse kinematics.
"""

from __future__ import annotations

import numpy as np

from app.core.jit import kernel
from app.core.kinematics import leg_lengths, stroke_violation

# prm layout: margin [m], r_b [m], min and max leg length [m]
PRM_MARGIN, PRM_RB, PRM_MIN_LENGTH, PRM_MAX_LENGTH, N_PRM = range(5)
# state layout: x_r, x_r', the reference of the last full check and its margin, checked?
ST_X, ST_V, ST_REF, ST_MARGIN, ST_CHECKED, N_STATE = 0, 6, 12, 18, 19, 20
# out layout: X_d, its rate and acceleration, clamp code and its details
OUT_POSE, OUT_VEL, OUT_ACC, OUT_CLAMP, OUT_INDEX, OUT_INFO, N_OUT = 0, 6, 12, 18, 19, 20, 23
NOT_CLAMPED, AXIS_LIMIT, STROKE_LIMIT = 0, 1, 2


@kernel
def step(coef: np.ndarray, limits: np.ndarray, home: np.ndarray, prm: np.ndarray,
         a: np.ndarray, b: np.ndarray, state: np.ndarray, wrench: np.ndarray,
         out: np.ndarray) -> None:
    """Advance one period under `wrench` (6,) [N, N m], base frame; write the reference."""
    x = np.empty(6)
    v = out[OUT_VEL:OUT_VEL + 6]
    acc = out[OUT_ACC:OUT_ACC + 6]
    for i in range(6):
        w = wrench[i] if coef[i, 9] != 0.0 else 0.0
        x0, v0 = state[ST_X + i], state[ST_V + i]
        x[i] = coef[i, 0] * x0 + coef[i, 1] * v0 + coef[i, 4] * w
        v[i] = coef[i, 2] * x0 + coef[i, 3] * v0 + coef[i, 5] * w
        acc[i] = (w - coef[i, 6] * v[i] - coef[i, 7] * x[i]) / coef[i, 8]
    clamp = NOT_CLAMPED
    for i in range(6):
        if abs(x[i]) > limits[i]:
            if clamp == NOT_CLAMPED:
                clamp = AXIS_LIMIT
                out[OUT_INDEX] = i
            x[i] = min(max(x[i], -limits[i]), limits[i])
    if not _surely_reachable(prm, state, x):
        lo = prm[PRM_MIN_LENGTH] + prm[PRM_MARGIN]
        hi = prm[PRM_MAX_LENGTH] - prm[PRM_MARGIN]
        pose = np.empty(6)
        for i in range(6):
            pose[i] = home[i] + x[i]
        lengths = np.empty(6)
        leg_lengths(a, b, pose, lengths)
        leg = stroke_violation(lengths, lo, hi, out[OUT_INFO:OUT_INFO + 3])
        if leg >= 0:
            clamp = STROKE_LIMIT
            out[OUT_INDEX] = leg
            _clamp(home, a, b, lo, hi, state[ST_X:ST_X + 6], x)
        else:
            state[ST_REF:ST_REF + 6] = x
            low, high = lengths[0], lengths[0]
            for i in range(1, 6):
                low, high = min(low, lengths[i]), max(high, lengths[i])
            state[ST_MARGIN] = min(low - lo, hi - high)
            state[ST_CHECKED] = 1.0
    out[OUT_CLAMP] = clamp
    if clamp != NOT_CLAMPED:
        v[:] = 0.0
        acc[:] = 0.0
    state[ST_X:ST_X + 6] = x
    state[ST_V:ST_V + 6] = v
    for i in range(6):
        out[OUT_POSE + i] = home[i] + x[i]


@kernel
def _surely_reachable(prm: np.ndarray, state: np.ndarray, x: np.ndarray) -> bool:
    if state[ST_CHECKED] == 0.0:
        return False
    r = state[ST_REF:ST_REF + 6]
    moved = (abs(x[0] - r[0]) + abs(x[1] - r[1]) + abs(x[2] - r[2])
             + prm[PRM_RB] * (abs(x[3] - r[3]) + abs(x[4] - r[4]) + abs(x[5] - r[5])))
    return moved < state[ST_MARGIN]


@kernel
def _clamp(home, a, b, lo, hi, x_last, x) -> None:
    """x becomes the point on the segment from x_last to x at the stroke boundary."""
    low, high = 0.0, 1.0
    trial = np.empty(6)
    lengths = np.empty(6)
    info = np.empty(3)
    for _ in range(20):
        mid = (low + high) / 2
        for i in range(6):
            trial[i] = home[i] + (x_last[i] + mid * (x[i] - x_last[i]))
        leg_lengths(a, b, trial, lengths)
        if stroke_violation(lengths, lo, hi, info) >= 0:
            high = mid
        else:
            low = mid
    for i in range(6):
        x[i] = x_last[i] + low * (x[i] - x_last[i])
