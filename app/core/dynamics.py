"""Kernels of the nominal rigid-body model in Euler coordinates (thesis eq. 4-5).

    F = M_o(X) Xddot + V_o(X, Xdot) + G_o(X)

Three forms, chosen by `kind` (packed by `app.model.dynamics`):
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
    # With E the Euler-rate map (omega = E rpy_dot), r = R c the COM offset in the base
    # frame, v_c = p_dot + omega x r = J_v Xdot with J_v = [I, -[r]x E], and
    # omega = J_w Xdot, J_w = [0, E]:
    #   M = m J_v^T J_v + J_w^T I_w J_w,  I_w = R diag(I) R^T
    #   V = m J_v^T (J_v_dot Xdot) + J_w^T (I_w (E_dot rpy_dot) + omega x I_w omega)
    #   G = J_v^T [0, 0, m g]
    # written out block by block in plain loops (quick to compile, no allocations).
    m, g = prm[0], prm[7]
    R = np.empty(9)
    rotation_entries(pose[3], pose[4], pose[5], R)
    cp, sp = math.cos(pose[4]), math.sin(pose[4])
    cy, sy = math.cos(pose[5]), math.sin(pose[5])
    dp, dy = vel[4], vel[5]
    E = np.empty((3, 3))
    E[0, 0], E[0, 1], E[0, 2] = cp * cy, -sy, 0.0
    E[1, 0], E[1, 1], E[1, 2] = cp * sy, cy, 0.0
    E[2, 0], E[2, 1], E[2, 2] = -sp, 0.0, 1.0
    Ed = np.empty((3, 3))
    Ed[0, 0], Ed[0, 1], Ed[0, 2] = -sp * cy * dp - cp * sy * dy, -cy * dy, 0.0
    Ed[1, 0], Ed[1, 1], Ed[1, 2] = -sp * sy * dp + cp * cy * dy, -sy * dy, 0.0
    Ed[2, 0], Ed[2, 1], Ed[2, 2] = -cp * dp, 0.0, 0.0
    rate = vel[3:6]
    omega, r, r_dot = np.empty(3), np.empty(3), np.empty(3)
    Iw = np.empty((3, 3))
    for i in range(3):
        omega[i] = E[i, 0] * rate[0] + E[i, 1] * rate[1] + E[i, 2] * rate[2]
        r[i] = R[3 * i] * prm[4] + R[3 * i + 1] * prm[5] + R[3 * i + 2] * prm[6]
        for j in range(3):
            Iw[i, j] = (R[3 * i] * prm[1] * R[3 * j] + R[3 * i + 1] * prm[2] * R[3 * j + 1]
                        + R[3 * i + 2] * prm[3] * R[3 * j + 2])
    _cross(omega, r, r_dot)
    Jr = np.empty((3, 3))    # rotational block of J_v: -[r]x E
    Jr_dot = np.empty((3, 3))
    col, tmp, tmp2 = np.empty(3), np.empty(3), np.empty(3)
    for j in range(3):
        for i in range(3):
            col[i] = E[i, j]
        _cross(r, col, tmp)
        _cross(r_dot, col, tmp2)
        for i in range(3):
            col[i] = Ed[i, j]
        _cross(r, col, col)
        for i in range(3):
            Jr[i, j] = -tmp[i]
            Jr_dot[i, j] = -tmp2[i] - col[i]
    EtIwE = np.zeros((3, 3))
    for i in range(3):
        for j in range(3):
            acc = 0.0
            for k in range(3):
                for n in range(3):
                    acc += E[k, i] * Iw[k, n] * E[n, j]
            EtIwE[i, j] = acc
    M[:, :] = 0.0
    for i in range(3):
        M[i, i] = m
        for j in range(3):
            M[i, 3 + j] = m * Jr[i, j]
            M[3 + j, i] = m * Jr[i, j]
            acc = 0.0
            for k in range(3):
                acc += Jr[k, i] * Jr[k, j]
            M[3 + i, 3 + j] = m * acc + EtIwE[i, j]
    a_v, inner, Iomega, gyro = np.empty(3), np.empty(3), np.empty(3), np.empty(3)
    for i in range(3):
        a_v[i] = Jr_dot[i, 0] * rate[0] + Jr_dot[i, 1] * rate[1] + Jr_dot[i, 2] * rate[2]
        Iomega[i] = Iw[i, 0] * omega[0] + Iw[i, 1] * omega[1] + Iw[i, 2] * omega[2]
    _cross(omega, Iomega, gyro)
    for i in range(3):
        acc = 0.0
        for k in range(3):
            e_dot_rate = Ed[k, 0] * rate[0] + Ed[k, 1] * rate[1] + Ed[k, 2] * rate[2]
            acc += Iw[i, k] * e_dot_rate
        inner[i] = acc + gyro[i]
    for i in range(3):
        V[i] = m * a_v[i]
        G[i] = m * g if i == 2 else 0.0
        acc_v, acc_w = 0.0, 0.0
        for k in range(3):
            acc_v += Jr[k, i] * a_v[k]
            acc_w += E[k, i] * inner[k]
        V[3 + i] = m * acc_v + acc_w
        G[3 + i] = Jr[2, i] * m * g


@kernel
def _cross(u: np.ndarray, v: np.ndarray, out: np.ndarray) -> None:
    """out = u x v (3,); out may be v."""
    x = u[1] * v[2] - u[2] * v[1]
    y = u[2] * v[0] - u[0] * v[2]
    z = u[0] * v[1] - u[1] * v[0]
    out[0], out[1], out[2] = x, y, z
