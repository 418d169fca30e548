"""Kernels of the thesis's sliding-mode controllers (eq. 13-15, 25, 28-30, 39, 41, 42).

Element-wise over the six axes, e = X_d - X, e_dot = Xd_dot - x2_hat, and
x^a = sgn(x)|x|^a:

    s    = e + lambda1 e^(l/h) + lambda2 e_dot^(p/q)                          (25)
    a_eq = Xd_ddot + e_dot^(2-p/q) (c_eq + c_eq_e |e|^(l/h-1)),
           c_eq = q / (p lambda2), c_eq_e = c_eq lambda1 l/h                  (29, 39, 41, 42)
    F    = M_o (a_eq - x3_hat + reaching term) + V_o + G_o,   tau = J^-T F    (28, 30)

Reaching terms (minus ds/dt of the laws):
    NRL  (15): k3(s) tanh(s/eta) + k2 |s|^g(s) sgn(s),
               k3 = 2 k1 / (eps + (1 - eps) e^(c - c|s|)), g = r for |s| >= 1, else 1
    QPRL (13): k1 |s|^m1 sgn(s) + k2 s                     (m1 = w1)
    DPRL (14): k1 |s|^w1 sgn(s) + k2 |s|^w2 sgn(s)

When a leg force exceeds the limit, tau is clipped and the observer's next input
u is recomputed from the clipped forces, u = M_o^-1 (J^T tau - V_o - G_o), so the
observer does not wind up. `app.control.controllers` packs the parameters
(PRM_* below) and documents the controller table.
"""

from __future__ import annotations

import math

import numpy as np

from app.core import dynamics, linalg
from app.core.jit import kernel
from app.core.observers import filtered_difference_step, linear_observer_step

# ctl_prm layout
(PRM_LAM1, PRM_LAM2, PRM_LH, PRM_PQ, PRM_LH1, PRM_PQ2, PRM_C_EQ, PRM_C_EQ_E,
 PRM_K1, PRM_K2, PRM_EPS, PRM_C, PRM_ETA, PRM_R, PRM_W1, PRM_W2,
 PRM_LIMIT, PRM_VEL_TAU, N_PRM) = range(19)
# kinds layout: observer (DIFFERENCE | LINEAR), reaching law, nominal model kind
KIND_OBSERVER, KIND_LAW, KIND_MODEL, N_KINDS = range(4)
DIFFERENCE, LINEAR = 0, 1
NRL, QPRL, DPRL = 0, 1, 2
# controller state cs: u (the observer's next input), filter x, filter v
CS_U, CS_X, CS_V, N_CS = 0, 6, 12, 18
# out layout: F, tau, s, x2_hat, x3_hat, saturated (1.0 per clipped leg)
OUT_F, OUT_TAU, OUT_S, OUT_X2, OUT_X3, OUT_SAT, N_OUT = 0, 6, 12, 18, 24, 30, 36
OK, NOT_FINITE = 0, 1


@kernel
def reaching_term(law: int, prm: np.ndarray, s: float) -> float:
    """The reaching law's term for one axis (minus its ds/dt)."""
    k1, k2 = prm[PRM_K1], prm[PRM_K2]
    if law == NRL:
        a = abs(s)
        eps, c = prm[PRM_EPS], prm[PRM_C]
        k3 = 2.0 * k1 / (eps + (1.0 - eps) * math.exp(c - c * a))
        return k3 * math.tanh(s * (1.0 / prm[PRM_ETA])) + k2 * (
            math.copysign(a ** prm[PRM_R], s) if a >= 1.0 else s)
    if law == QPRL:
        return k1 * math.copysign(abs(s) ** prm[PRM_W1], s) + k2 * s
    a = abs(s)
    return math.copysign(k1 * a ** prm[PRM_W1] + k2 * a ** prm[PRM_W2], s)


@kernel
def step(kinds: np.ndarray, prm: np.ndarray, H: np.ndarray, w: np.ndarray, cs: np.ndarray,
         model_prm: np.ndarray, Mc: np.ndarray, Gc: np.ndarray, dt: float,
         pose: np.ndarray, xd: np.ndarray, vd: np.ndarray, ad: np.ndarray, J: np.ndarray,
         out: np.ndarray) -> int:
    """One control period: observer, surface, reaching law, F, tau = J^-T F, limit.

    pose: X from FK of the measured legs; xd, vd, ad: reference and its rates;
    J (6, 6) at pose. Writes `out` (N_OUT, layout OUT_*); returns OK or NOT_FINITE
    (a singular Jacobian: tau is not finite).
    """
    u = cs[CS_U:CS_U + 6]
    x2 = out[OUT_X2:OUT_X2 + 6]
    x3 = out[OUT_X3:OUT_X3 + 6]
    if kinds[KIND_OBSERVER] == LINEAR:
        linear_observer_step(H, w, pose, u, x2, x3)
    else:
        filtered_difference_step(prm[PRM_VEL_TAU], dt, cs[CS_X:CS_X + 6], cs[CS_V:CS_V + 6],
                                 pose)
        x2[:] = cs[CS_V:CS_V + 6]
        x3[:] = 0.0
    M = np.empty((6, 6))
    V = np.empty(6)
    G = np.empty(6)
    dynamics.terms(kinds[KIND_MODEL], model_prm, Mc, Gc, pose, x2, M, V, G)
    lam1, lam2, lh, pq = prm[PRM_LAM1], prm[PRM_LAM2], prm[PRM_LH], prm[PRM_PQ]
    lh1, pq2, c_eq, c_eq_e = prm[PRM_LH1], prm[PRM_PQ2], prm[PRM_C_EQ], prm[PRM_C_EQ_E]
    s = out[OUT_S:OUT_S + 6]
    v = np.empty(6)
    law = kinds[KIND_LAW]
    for i in range(6):
        e, ed = xd[i] - pose[i], vd[i] - x2[i]
        ae, aed = abs(e), abs(ed)
        pe, pd, q = ae ** lh, aed ** pq, aed ** pq2
        if e < 0.0:
            pe = -pe
        if ed < 0.0:
            pd, q = -pd, -q
        s[i] = e + lam1 * pe + lam2 * pd                               # (25)
        base = ad[i] + q * (c_eq + c_eq_e * ae ** lh1) - x3[i]         # a_eq - x3_hat
        v[i] = base + reaching_term(law, prm, s[i])
    F = out[OUT_F:OUT_F + 6]
    tau = out[OUT_TAU:OUT_TAU + 6]
    linalg.matvec(M, v, F)
    for i in range(6):
        F[i] = F[i] + V[i] + G[i]
    work = np.empty((6, 7))
    linalg.solve_transposed(J, F, tau, work)
    peak = 0.0
    for i in range(6):
        if not abs(tau[i]) < 1e300:  # NaN or inf
            return NOT_FINITE
        peak = max(peak, abs(tau[i]))
    limit = prm[PRM_LIMIT]
    sat = out[OUT_SAT:OUT_SAT + 6]
    sat[:] = 0.0
    if peak > limit:
        for i in range(6):
            if abs(tau[i]) > limit:
                sat[i] = 1.0
            tau[i] = min(max(tau[i], -limit), limit)
        linalg.matvec_transposed(J, tau, F)
        rhs = np.empty(6)
        for i in range(6):
            rhs[i] = F[i] - V[i] - G[i]
        linalg.solve(M, rhs, v, work)
    u[:] = v
    return OK
