"""Kinematics kernels of the 6-UPS Stewart platform (thesis eq. 1-3).

Pose X = [px, py, pz, roll, pitch, yaw], R = Rz(yaw) Ry(pitch) Rx(roll); leg i
joins the base joint a_i (6, 3) to the platform joint b_i (6, 3, platform frame);
its length is d_i = |p + R b_i - a_i|. J maps Euler rates to leg rates,
d(lengths)/dt = J dX/dt, and F = J^T tau (virtual work).

The facade `app.model.kinematics.StewartGeometry` documents the conventions and
validates the inputs; these kernels are the only implementation.
"""

from __future__ import annotations

import math

import numpy as np

from app.core.jit import kernel
from app.core.linalg import solve
from sim.rotation import rotation_entries  # the one rotation kernel; re-exported


@kernel
def leg_lengths(a: np.ndarray, b: np.ndarray, pose: np.ndarray, d: np.ndarray) -> None:
    """Pin-to-pin leg lengths d (6,) [m] at `pose` (eq. 1)."""
    R = np.empty(9)
    rotation_entries(pose[3], pose[4], pose[5], R)
    px, py, pz = pose[0], pose[1], pose[2]
    for i in range(6):
        bx, by, bz = b[i, 0], b[i, 1], b[i, 2]
        lx = R[0] * bx + R[1] * by + R[2] * bz + px - a[i, 0]
        ly = R[3] * bx + R[4] * by + R[5] * bz + py - a[i, 1]
        lz = R[6] * bx + R[7] * by + R[8] * bz + pz - a[i, 2]
        d[i] = math.sqrt(lx * lx + ly * ly + lz * lz)


@kernel
def lengths_and_jacobian(a: np.ndarray, b: np.ndarray, pose: np.ndarray, d: np.ndarray,
                         J: np.ndarray) -> None:
    """Leg lengths d (6,) and the Jacobian J (6, 6) on Euler rates (eq. 2-3).

    Row i: [n_i, ((R b_i) x n_i) E] with n_i the unit leg vector and E the map
    from Euler rates to the world angular velocity.
    """
    R = np.empty(9)
    rotation_entries(pose[3], pose[4], pose[5], R)
    cp, sp = math.cos(pose[4]), math.sin(pose[4])
    cy, sy = math.cos(pose[5]), math.sin(pose[5])
    e00, e10, e20 = cp * cy, cp * sy, -sp  # first column of E; the others are (-sy, cy, 0), z
    px, py, pz = pose[0], pose[1], pose[2]
    for i in range(6):
        bx, by, bz = b[i, 0], b[i, 1], b[i, 2]
        qx = R[0] * bx + R[1] * by + R[2] * bz
        qy = R[3] * bx + R[4] * by + R[5] * bz
        qz = R[6] * bx + R[7] * by + R[8] * bz
        lx, ly, lz = qx + px - a[i, 0], qy + py - a[i, 1], qz + pz - a[i, 2]
        di = math.sqrt(lx * lx + ly * ly + lz * lz)
        nx, ny, nz = lx / di, ly / di, lz / di
        cx, cyy, cz = qy * nz - qz * ny, qz * nx - qx * nz, qx * ny - qy * nx
        d[i] = di
        J[i, 0], J[i, 1], J[i, 2] = nx, ny, nz
        J[i, 3] = cx * e00 + cyy * e10 + cz * e20
        J[i, 4] = -cx * sy + cyy * cy
        J[i, 5] = cz


@kernel
def forward(a: np.ndarray, b: np.ndarray, target: np.ndarray, x: np.ndarray, J: np.ndarray,
            have_jacobian: bool, tol: float, max_iter: int) -> bool:
    """Forward kinematics by chord Newton from the guess in x (6,); True when converged.

    target: measured leg lengths (6,) [m]. J (6, 6): the Jacobian at the guess when
    `have_jacobian` (the loop evaluated it last tick), else evaluated here. One
    Jacobian serves every step while the residual falls at least tenfold a step;
    it is refreshed otherwise. Converged when every residual is below `tol` [m];
    x then holds the pose. False on divergence or a singular Jacobian.
    """
    d = np.empty(6)
    r = np.empty(6)
    dx = np.empty(6)
    work = np.empty((6, 7))
    fresh = have_jacobian
    last = math.inf
    for _ in range(max_iter):
        if not fresh:
            lengths_and_jacobian(a, b, x, d, J)
            fresh = True
        else:
            leg_lengths(a, b, x, d)
        err = 0.0
        for i in range(6):
            r[i] = d[i] - target[i]
            if abs(r[i]) > err or r[i] != r[i]:
                err = abs(r[i])
        if err < tol:
            return True
        if not err < 1.0:  # NaN, or diverged beyond any leg
            return False
        if err > 0.1 * last:  # slow progress: refresh the Jacobian here first
            lengths_and_jacobian(a, b, x, d, J)
        last = err
        solve(J, r, dx, work)
        if not math.isfinite(dx[0]):  # singular
            return False
        for i in range(6):
            x[i] = x[i] - dx[i]
    return False


@kernel
def stroke_violation(lengths: np.ndarray, lo: float, hi: float, info: np.ndarray) -> int:
    """Index of the first leg outside [lo, hi] [m], or -1.

    info = (its length, the limit, -1 below | +1 above)."""
    low, high = lengths[0], lengths[0]
    for i in range(1, 6):
        low = min(low, lengths[i])
        high = max(high, lengths[i])
    if lo <= low and high <= hi:
        return -1
    for i in range(6):
        if lengths[i] < lo:
            info[0], info[1], info[2] = lengths[i], lo, -1.0
            return i
        if lengths[i] > hi:
            info[0], info[1], info[2] = lengths[i], hi, 1.0
            return i
    info[0], info[1], info[2] = math.nan, lo, 0.0  # a NaN length
    return 0
