"""Nominal rigid-body dynamics of the platform in Euler coordinates (thesis eq. 4-5).

    F = M_o(X) Xddot + V_o(X, Xdot) + G_o(X)

F is the generalized force conjugate to X = [p; roll, pitch, yaw] (F = J.T tau,
`app.kinematics`). The platform is one rigid body of mass m with principal
inertia I_b about its centre of mass; by default the COM is the platform
centre P (the thesis's model). `com_offset` [m, platform frame] moves it, e.g.
to fold a handle and sensor into the model: then the translational and
rotational parts couple.

The legs are not in the nominal model: their weight and inertia are the
uncertainty the observers absorb (spec Section 1).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.kinematics import euler_rate_matrix, euler_rate_matrix_dot, rotation

GRAVITY = 9.81  # [m/s^2]


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


@dataclass(frozen=True)
class NominalDynamics:
    """Nominal model of the platform.

    mass: [kg]; inertia: (3,) principal inertia about the COM, platform axes [kg m^2];
    com_offset: (3,) COM in the platform frame [m]; gravity: [m/s^2] along -z.
    """

    mass: float
    inertia: tuple[float, float, float]
    com_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)
    gravity: float = GRAVITY

    @staticmethod
    def from_description(desc, include_handle: bool = False) -> NominalDynamics:
        """The thesis's model (platform alone), or with sensor and handle as a COM offset."""
        m, inertia = desc.platform_mass, tuple(desc.platform_inertia)
        if not include_handle:
            return NominalDynamics(m, inertia)
        parts = [(m, 0.0), (desc.sensor.mass, desc.sensor.height / 2),
                 (desc.handle.mass, desc.sensor.height + desc.handle.com_height)]
        total = sum(pm for pm, _ in parts)
        zc = sum(pm * z for pm, z in parts) / total
        # Point masses on the axis about the new COM (parallel axis theorem for x, y).
        extra = sum(pm * (z - zc) ** 2 for pm, z in parts)
        return NominalDynamics(total, (inertia[0] + extra, inertia[1] + extra, inertia[2]),
                               (0.0, 0.0, zc))

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M_o (6, 6), V_o (6,) = the Coriolis/centrifugal force vector, G_o (6,)."""
        if self.com_offset == (0.0, 0.0, 0.0):
            return self._terms_centred(pose, vel)
        return self._terms_offset(np.asarray(pose, float), np.asarray(vel, float))

    def _terms_centred(self, pose, vel):
        # Body-frame form: omega_b = E_b rpy_dot with E_b = R.T E, which depends on
        # roll and pitch only; plain floats beat numpy at this size.
        phi, th = float(pose[3]), float(pose[4])
        dphi, dth, dpsi = float(vel[3]), float(vel[4]), float(vel[5])
        cf, sf, ct, st = math.cos(phi), math.sin(phi), math.cos(th), math.sin(th)
        Ix, Iy, Iz = self.inertia
        w = (dphi - st * dpsi, cf * dth + sf * ct * dpsi, -sf * dth + cf * ct * dpsi)
        a = (-ct * dth * dpsi,
             -sf * dphi * dth + (cf * ct * dphi - sf * st * dth) * dpsi,
             -cf * dphi * dth + (-sf * ct * dphi - cf * st * dth) * dpsi)
        Iw = (Ix * w[0], Iy * w[1], Iz * w[2])
        h = (Ix * a[0] + w[1] * Iw[2] - w[2] * Iw[1],
             Iy * a[1] + w[2] * Iw[0] - w[0] * Iw[2],
             Iz * a[2] + w[0] * Iw[1] - w[1] * Iw[0])
        m = self.mass
        # E_b.T diag(I_b) E_b and E_b.T h, written out (E_b has three zeros).
        m02 = -st * Ix
        m11 = cf * cf * Iy + sf * sf * Iz
        m12 = sf * cf * ct * (Iy - Iz)
        m22 = st * st * Ix + ct * ct * (sf * sf * Iy + cf * cf * Iz)
        M = np.array([[m, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, m, 0.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, m, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, Ix, 0.0, m02],
                      [0.0, 0.0, 0.0, 0.0, m11, m12], [0.0, 0.0, 0.0, m02, m12, m22]])
        V = np.array([0.0, 0.0, 0.0, h[0], cf * h[1] - sf * h[2],
                      -st * h[0] + ct * (sf * h[1] + cf * h[2])])
        G = np.array([0.0, 0.0, m * self.gravity, 0.0, 0.0, 0.0])
        return M, V, G

    def _terms_offset(self, pose, vel):
        rpy, rpy_dot = pose[3:6], vel[3:6]
        R = rotation(rpy)
        E = euler_rate_matrix(rpy)
        Ed = euler_rate_matrix_dot(rpy, rpy_dot)
        omega = E @ rpy_dot
        Iw = R @ np.diag(self.inertia) @ R.T
        rc = R @ np.asarray(self.com_offset)
        # COM velocity v_c = pdot + omega x rc = J_v Xdot, J_v = [I, -[rc]x E].
        Jv = np.hstack([np.eye(3), -_skew(rc) @ E])
        rc_dot = np.cross(omega, rc)
        Jv_dot = np.hstack([np.zeros((3, 3)), -_skew(rc_dot) @ E - _skew(rc) @ Ed])
        Jw = np.hstack([np.zeros((3, 3)), E])
        Jw_dot = np.hstack([np.zeros((3, 3)), Ed])
        vel = np.asarray(vel, float)
        M = self.mass * Jv.T @ Jv + Jw.T @ Iw @ Jw
        V = self.mass * Jv.T @ (Jv_dot @ vel) + Jw.T @ (Iw @ (Jw_dot @ vel)
                                                       + np.cross(omega, Iw @ omega))
        G = Jv.T @ np.array([0.0, 0.0, self.mass * self.gravity])
        return M, V, G


@dataclass(frozen=True, eq=False)
class ConstantDynamics:
    """A model with a constant mass matrix M (6, 6) and gravity force G (6,), no Coriolis
    terms: the whole mechanism linearized at one pose (`nominal_model(..., "identified")`)."""

    M: np.ndarray
    G: np.ndarray

    def __post_init__(self) -> None:
        self.M.setflags(write=False)
        self.G.setflags(write=False)

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.M, _ZERO6, self.G


_ZERO6 = np.zeros(6)
_ZERO6.setflags(write=False)

NOMINAL_MODELS = ("rigid-top", "platform", "with-handle", "identified")


def nominal_model(desc, kind: str = "rigid-top") -> NominalDynamics:
    """The controllers' nominal model of a described device.

    - "platform": the thesis's model, the platform alone.
    - "rigid-top": the platform with the F/T sensor body and the handle lumped
      into one body centred at P (their masses are in the device file). Our
      sensor (226 g) and handle outweigh the platform (145 g); with the
      platform-only model the observer loops lose stability under the faults.
    - "with-handle": the same parts with their true COM offset (couples
      translation and rotation; ~10x slower to evaluate).
    - "identified": the whole mechanism, legs included, linearized at home: the
      MJCF built from the description, measured in MuJoCo (`ConstantDynamics`).
    The legs are in none of them: they stay the uncertainty the observers absorb.
    """
    if kind == "platform":
        return NominalDynamics.from_description(desc)
    if kind == "identified":
        from sim.mujoco_device import MujocoDevice

        M, G = MujocoDevice(desc, ft_noise=False).effective_dynamics()
        return ConstantDynamics(M, G)
    full = NominalDynamics.from_description(desc, include_handle=True)
    if kind == "with-handle":
        return full
    if kind == "rigid-top":
        zc = full.com_offset[2]
        extra = full.mass * zc * zc  # inertia back about P (parallel axes)
        ix, iy, iz = (float(v) for v in full.inertia)
        return NominalDynamics(full.mass, (ix + extra, iy + extra, iz))
    raise ValueError(f"unknown nominal model {kind!r}; expected one of {', '.join(NOMINAL_MODELS)}")
