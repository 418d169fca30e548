"""Kernels of the nominal rigid-body model in Euler coordinates (thesis eq. 4-5).

    F = M_o(X) Xddot + V_o(X, Xdot) + G_o(X)

Three forms, chosen by `kind` (packed by `app.dynamics`):
- CENTRED: one rigid body, COM at the platform centre P (the thesis's model);
- OFFSET: the same body with its COM offset c in the platform frame (translation
  and rotation couple);
- CONSTANT: a constant mass matrix and gravity force, no Coriolis terms (the
  whole mechanism linearized at one pose).
prm = [mass, Ix, Iy, Iz, cx, cy, cz, gravity] (kg, kg m^2 about the COM in
platform axes, m, m/s^2); Mc (6, 6), Gc (6,) for CONSTANT.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.jit import kernel
from app.core.kinematics import rotation_entries

CENTRED, OFFSET, CONSTANT = 0, 1, 2
N_PRM = 8


@kernel
def terms(kind: int, prm: np.ndarray, Mc: np.ndarray, Gc: np.ndarray, pose: np.ndarray,
          vel: np.ndarray, M: np.ndarray, V: np.ndarray, G: np.ndarray) -> None:
    """M_o (6, 6), V_o (6,) and G_o (6,) at pose (6,) and velocity vel (6,) into M, V, G."""
    if kind == CONSTANT:
        M[:, :] = Mc
        V[:] = 0.0
        G[:] = Gc
    elif kind == CENTRED:
        _centred(prm, pose, vel, M, V, G)
    else:
        _offset(prm, pose, vel, M, V, G)


@kernel
def _centred(prm, pose, vel, M, V, G) -> None:
    # Body-frame form: omega_b = E_b rpy_dot with E_b = R^T E, which depends on roll
    # and pitch only; E_b^T diag(I_b) E_b and E_b^T h written out (E_b has three zeros).
    m, Ix, Iy, Iz, g = prm[0], prm[1], prm[2], prm[3], prm[7]
    phi, th = pose[3], pose[4]
    dphi, dth, dpsi = vel[3], vel[4], vel[5]
    cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
    w0, w1, w2 = dphi - st * dpsi, cf * dth + sf * ct * dpsi, -sf * dth + cf * ct * dpsi
    a0 = -ct * dth * dpsi
    a1 = -sf * dphi * dth + (cf * ct * dphi - sf * st * dth) * dpsi
    a2 = -cf * dphi * dth + (-sf * ct * dphi - cf * st * dth) * dpsi
    Iw0, Iw1, Iw2 = Ix * w0, Iy * w1, Iz * w2
    h0 = Ix * a0 + w1 * Iw2 - w2 * Iw1
    h1 = Iy * a1 + w2 * Iw0 - w0 * Iw2
    h2 = Iz * a2 + w0 * Iw1 - w1 * Iw0
    M[:, :] = 0.0
    M[0, 0] = M[1, 1] = M[2, 2] = m
    M[3, 3] = Ix
    M[3, 5] = M[5, 3] = -st * Ix
    M[4, 4] = cf * cf * Iy + sf * sf * Iz
    M[4, 5] = M[5, 4] = sf * cf * ct * (Iy - Iz)
    M[5, 5] = st * st * Ix + ct * ct * (sf * sf * Iy + cf * cf * Iz)
    V[0] = V[1] = V[2] = 0.0
    V[3] = h0
    V[4] = cf * h1 - sf * h2
    V[5] = -st * h0 + ct * (sf * h1 + cf * h2)
    G[:] = 0.0
    G[2] = m * g


@kernel
def _offset(prm, pose, vel, M, V, G) -> None:
    # Jacobians of the COM velocity and the angular velocity on Xdot:
    # v_c = J_v Xdot, J_v = [I, -[R c]x E]; omega = J_w Xdot, J_w = [0, E].
    # (Plain loops: numba's matrix product would need SciPy's BLAS.)
    m, g = prm[0], prm[7]
    Rf = np.empty(9)
    rotation_entries(pose[3], pose[4], pose[5], Rf)
    R = Rf.reshape((3, 3))
    cp, sp = math.cos(pose[4]), math.sin(pose[4])
    cy, sy = math.cos(pose[5]), math.sin(pose[5])
    dp, dy = vel[4], vel[5]
    E = np.array([[cp * cy, -sy, 0.0], [cp * sy, cy, 0.0], [-sp, 0.0, 1.0]])
    Ed = np.array([[-sp * cy * dp - cp * sy * dy, -cy * dy, 0.0],
                   [-sp * sy * dp + cp * cy * dy, -sy * dy, 0.0],
                   [-cp * dp, 0.0, 0.0]])
    omega = _mv(E, vel[3:6].copy())
    Iw = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            for k in range(3):
                Iw[i, j] += R[i, k] * prm[1 + k] * R[j, k]
    rc = _mv(R, prm[4:7].copy())
    rc_dot = _cross(omega, rc)
    Jv = np.zeros((3, 6))
    Jv_dot = np.zeros((3, 6))
    Jw = np.zeros((3, 6))
    Jw_dot = np.zeros((3, 6))
    for i in range(3):
        Jv[i, i] = 1.0
    Jv[:, 3:] = -_mm(_skew(rc), E)
    Jv_dot[:, 3:] = -_mm(_skew(rc_dot), E) - _mm(_skew(rc), Ed)
    Jw[:, 3:] = E
    Jw_dot[:, 3:] = Ed
    v = vel.copy()
    JvT, JwT = Jv.T.copy(), Jw.T.copy()
    M[:, :] = m * _mm(JvT, Jv) + _mm(_mm(JwT, Iw), Jw)
    inner = _mv(Iw, _mv(Jw_dot, v)) + _cross(omega, _mv(Iw, omega))
    V[:] = m * _mv(JvT, _mv(Jv_dot, v)) + _mv(JwT, inner)
    G[:] = _mv(JvT, np.array([0.0, 0.0, m * g]))


@kernel
def _mm(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    out = np.zeros((a.shape[0], b.shape[1]))
    for i in range(a.shape[0]):
        for j in range(b.shape[1]):
            acc = 0.0
            for k in range(a.shape[1]):
                acc += a[i, k] * b[k, j]
            out[i, j] = acc
    return out


@kernel
def _mv(a: np.ndarray, x: np.ndarray) -> np.ndarray:
    out = np.zeros(a.shape[0])
    for i in range(a.shape[0]):
        acc = 0.0
        for k in range(a.shape[1]):
            acc += a[i, k] * x[k]
        out[i] = acc
    return out


@kernel
def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.array([u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                     u[0] * v[1] - u[1] * v[0]])


@kernel
def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])
