"""Kinematics of the 6-UPS Stewart platform (thesis eq. 1-3).

Pose X = [px, py, pz, roll, pitch, yaw] of the platform centre P in the base
frame {O} [m, rad], R = Rz(yaw) Ry(pitch) Rx(roll). Leg i joins the base joint
a_i (universal, base frame) to the platform joint b_i (spherical, platform
frame); its length is d_i = |p + R b_i - a_i|. Rows are in thesis leg order 1..6.

The Jacobian J maps Euler rates to leg rates, d(lengths)/dt = J @ dX/dt; by
virtual work the generalized force conjugate to X is F = J.T @ tau.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.core import kinematics as kernels
from app.core.arrays import f64
from app.errors import HapticTeleopError
from sim.rotation import rotation


class KinematicsError(HapticTeleopError):
    """Forward kinematics did not converge (leg lengths no pose can have, or a bad guess)."""


class WorkspaceError(HapticTeleopError):
    """A pose needs a leg outside its stroke."""


def stroke_message(leg: int, info: np.ndarray) -> str:
    """The reason of a stroke violation found by the kernel (leg index, info = (length,
    limit, -1 below | +1 above))."""
    length, limit, side = info
    word = "below its minimum" if side < 0 else "above its maximum"
    return f"leg {leg + 1} would be {length * 1000:.3f} mm, {word} {limit * 1000:.3f} mm"


def fk_failure(lengths) -> str:
    return ("forward kinematics did not converge for leg lengths "
            f"{np.array2string(np.asarray(lengths) * 1000, precision=2)} mm; "
            "the lengths may be inconsistent (a sensor fault) or far from the last pose")


@dataclass(frozen=True)
class StewartGeometry:
    """Joint coordinates, stroke and home pose of a Stewart device.

    base_joints: (6, 3) a_i in the base frame [m].
    platform_joints: (6, 3) b_i in the platform frame [m].
    min_length, max_length: pin-to-pin leg length limits [m].
    home: (6,) home pose.
    """

    base_joints: np.ndarray
    platform_joints: np.ndarray
    min_length: float
    max_length: float
    home: np.ndarray
    # Writable contiguous copies of the joints for the kernels (one compiled variant, not two).
    a: np.ndarray = field(init=False, repr=False, compare=False)
    b: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("base_joints", "platform_joints", "home"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "a", np.array(self.base_joints))
        object.__setattr__(self, "b", np.array(self.platform_joints))

    # -- inverse kinematics (kernels in app.core.kinematics) ----------------
    def legs(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """Leg vectors l_i = p + R b_i - a_i (6, 3) and the rotated joints R b_i (6, 3)."""
        Rb = self.platform_joints @ rotation(pose[3:6]).T
        return Rb + (np.asarray(pose[:3]) - self.base_joints), Rb

    def leg_lengths(self, pose) -> np.ndarray:
        """Pin-to-pin leg lengths d_i (6,) [m]."""
        d = np.empty(6)
        kernels.leg_lengths(self.a, self.b, f64(pose), d)
        return d

    def lengths_and_jacobian(self, pose) -> tuple[np.ndarray, np.ndarray]:
        """Leg lengths (6,) and the Jacobian (6, 6) at `pose`, sharing the work."""
        d, J = np.empty(6), np.empty((6, 6))
        kernels.lengths_and_jacobian(self.a, self.b, f64(pose), d, J)
        return d, J

    def jacobian(self, pose) -> np.ndarray:
        """J (6, 6): d(lengths)/dt = J @ dX/dt with X in Euler coordinates; F = J.T @ tau."""
        return self.lengths_and_jacobian(pose)[1]

    def twist_jacobian(self, pose) -> np.ndarray:
        """J_t (6, 6) on the twist [v; omega_world]: rows [n_i, (R b_i) x n_i]."""
        l, Rb = self.legs(pose)
        n = l / np.linalg.norm(l, axis=1)[:, None]
        return np.hstack([n, np.cross(Rb, n)])

    # -- forward kinematics ---------------------------------------------------
    def forward(self, lengths, guess=None, tol: float = 1e-12, max_iter: int = 30,
                guess_jacobian: np.ndarray | None = None) -> np.ndarray:
        """Pose whose leg lengths are `lengths` [m], by Newton-Raphson from `guess` (default home).

        Warm-started from the last tick the pose is 1-2 steps away, so one
        Jacobian serves every step while the residual falls at least tenfold a
        step (chord Newton); it is refreshed otherwise. `guess_jacobian`, the
        Jacobian at `guess` when the caller has it (the loop computed it last
        tick), spares the first evaluation. Converged when every leg-length
        residual is below `tol` [m]. Raises KinematicsError when it does not
        converge within `max_iter` steps.
        """
        target = f64(lengths)
        x = np.array(self.home if guess is None else guess, dtype=float)
        have_jacobian = guess is not None and guess_jacobian is not None
        J = np.array(guess_jacobian, dtype=float) if have_jacobian else np.empty((6, 6))
        if kernels.forward(self.a, self.b, target, x, J, have_jacobian, tol, max_iter):
            return x
        raise KinematicsError(fk_failure(target))

    # -- workspace ------------------------------------------------------------
    def workspace_violation(self, pose, margin: float = 0.0) -> str | None:
        """None when every leg is within [min + margin, max - margin]; otherwise the reason."""
        return self.stroke_violation(self.leg_lengths(pose), margin)

    def stroke_violation(self, lengths, margin: float = 0.0) -> str | None:
        """None when every leg length [m] is within its stroke (less `margin`); else the reason."""
        info = np.empty(3)
        leg = kernels.stroke_violation(f64(lengths), self.min_length + margin,
                                       self.max_length - margin, info)
        return None if leg < 0 else stroke_message(leg, info)

    def check_workspace(self, pose, margin: float = 0.0) -> None:
        """Raise WorkspaceError naming the leg and the limit when `pose` is out of reach."""
        reason = self.workspace_violation(pose, margin)
        if reason:
            raise WorkspaceError(f"pose out of the workspace: {reason}")
