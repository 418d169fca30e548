"""The estimated-model file `haptic-teleop identify` writes, and the model it gives.

    mass = 0.42            # [kg] the moving body (platform, sensor, handle)
    mass_std = 0.003
    com = [0.0, 0.0, 0.03] # [m] in the platform frame, from the platform centre P
    com_std = [...]
    inertia = [ixx, iyy, izz, ixy, ixz, iyz]   # [kg m^2] about the COM, platform axes
    inertia_std = [...]
    leg_mass = 0.02        # [kg] lumped mass moving along each leg
    leg_mass_std = 0.001
    residual_rms_n = 0.05  # fit residual [N, N m]

As a nominal model (`nominal = "estimated"`, `nominal_file = ...`): like
"identified", the mechanism at home as constant terms: the rigid body's M and
G at home plus the lumped leg masses' m_leg J^T J and weight J^T (m_leg g u_z)
(J the Jacobian at home, u_z the legs' vertical direction cosines).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from app.model.dynamics import GRAVITY, ConstantDynamics
from app.model.kinematics import StewartGeometry
from sim.table import load_toml


@dataclass(frozen=True)
class EstimatedModel:
    mass: float
    com: tuple[float, float, float]
    inertia: tuple[float, ...]          # (6,) ixx, iyy, izz, ixy, ixz, iyz about the COM
    leg_mass: float = 0.0
    mass_std: float = 0.0
    com_std: tuple[float, ...] = (0.0, 0.0, 0.0)
    inertia_std: tuple[float, ...] = (0.0,) * 6
    leg_mass_std: float = 0.0
    residual_rms_n: float = 0.0
    samples: int = 0

    def dynamics(self, geometry: StewartGeometry) -> ConstantDynamics:
        """The model as the controllers use it: rigid body and legs at `geometry.home`, constant."""
        M, G = body_terms_at(geometry.home, self.mass, self.com, self.inertia)
        _, J = geometry.lengths_and_jacobian(geometry.home)
        u_z = leg_axes(geometry, geometry.home)[:, 2]
        M = M + self.leg_mass * J.T @ J
        G = G + self.leg_mass * GRAVITY * J.T @ u_z
        return ConstantDynamics(M, G)

    def to_toml(self) -> str:
        def vec(v):
            return "[" + ", ".join(f"{x:.6g}" for x in v) + "]"
        return "\n".join([
            "# Estimated model of the moving body (haptic-teleop identify).",
            "# Use it with nominal = \"estimated\" and nominal_file = \"<this file>\".",
            f"mass = {self.mass:.6g}", f"mass_std = {self.mass_std:.3g}",
            f"com = {vec(self.com)}", f"com_std = {vec(self.com_std)}",
            f"inertia = {vec(self.inertia)}", f"inertia_std = {vec(self.inertia_std)}",
            f"leg_mass = {self.leg_mass:.6g}", f"leg_mass_std = {self.leg_mass_std:.3g}",
            f"residual_rms_n = {self.residual_rms_n:.4g}", f"samples = {self.samples}", ""])


def inertia_matrix(inertia) -> np.ndarray:
    """(3, 3) from (ixx, iyy, izz, ixy, ixz, iyz)."""
    ixx, iyy, izz, ixy, ixz, iyz = inertia
    return np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])


def _skew(v) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def body_terms_at(pose, mass: float, com, inertia) -> tuple[np.ndarray, np.ndarray]:
    """M (6, 6) and G (6,) in Euler coordinates of a rigid body at `pose`, at rest.

    com: (3,) [m] platform frame; inertia: (6,) about the COM, platform axes [kg m^2].
    """
    from sim.rotation import euler_rate_matrix, rotation

    rpy = np.asarray(pose, float)[3:6]
    R, E = rotation(rpy), euler_rate_matrix(rpy)
    rc = R @ np.asarray(com, float)
    Jv = np.hstack([np.eye(3), -_skew(rc) @ E])     # COM velocity = Jv Xdot
    Jw = np.hstack([np.zeros((3, 3)), E])           # omega = Jw Xdot
    Iw = R @ inertia_matrix(inertia) @ R.T
    M = mass * Jv.T @ Jv + Jw.T @ Iw @ Jw
    G = Jv.T @ np.array([0.0, 0.0, mass * GRAVITY])
    return M, G


def leg_axes(geometry, pose) -> np.ndarray:
    """Unit vectors (6, 3) from base joint to platform joint, world frame."""
    from sim.rotation import rotation

    p = np.asarray(pose, float)
    tips = p[:3] + geometry.platform_joints @ rotation(p[3:6]).T
    d = tips - geometry.base_joints
    return d / np.linalg.norm(d, axis=1, keepdims=True)


def load_model(path) -> EstimatedModel:
    """Read a model file; a missing file, key or bad value is an `InputError` naming it."""
    from app.errors import InputError

    if path is None:
        raise InputError('nominal = "estimated" needs nominal_file = "MODEL.toml" '
                         "(written by `haptic-teleop identify`)")
    t = load_toml(Path(path))
    mass = t.number("mass", positive=True)
    com = t.vector("com", 3)
    inertia = t.vector("inertia")
    if len(inertia) not in (3, 6):
        raise t.error("inertia", f"expected 3 or 6 numbers, got {len(inertia)}")
    if any(v <= 0 for v in inertia[:3]):
        raise t.error("inertia", f"principal terms must be > 0, got {list(inertia[:3])}")
    inertia = tuple(inertia) + (0.0,) * (6 - len(inertia))
    model = EstimatedModel(
        mass, com, inertia, t.number("leg_mass", 0.0), t.number("mass_std", 0.0),
        t.vector("com_std", 3, (0.0,) * 3), t.vector("inertia_std", None, (0.0,) * 6),
        t.number("leg_mass_std", 0.0), t.number("residual_rms_n", 0.0),
        t.integer("samples", 0))
    t.finish()
    return model
