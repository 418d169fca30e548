"""Nominal rigid-body dynamics of the platform in Euler coordinates (thesis eq. 4-5).

    F = M_o(X) Xddot + V_o(X, Xdot) + G_o(X)

F is the generalized force conjugate to X = [p; roll, pitch, yaw] (F = J.T tau,
`app.model.kinematics`). The platform is one rigid body of mass m with principal
inertia I_b about its centre of mass; by default the COM is the platform
centre P (the thesis's model). `com_offset` [m, platform frame] moves it, e.g.
to fold a handle and sensor into the model: then the translational and
rotational parts couple.

The legs are not in this rigid-body model: their weight and inertia are
uncertainty the observers absorb; only the `identified` (and an `estimated`) model
carries them (docs/device.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Protocol

import numpy as np

from app.core import dynamics as kernels

GRAVITY = 9.81  # [m/s^2]


@dataclass(frozen=True, eq=False)
class PackedModel:
    """A nominal model as the control kernels take it (`app.core.dynamics`):
    kind (CENTRED | OFFSET | CONSTANT), prm (8,), Mc (6, 6), Gc (6,)."""

    kind: int
    prm: np.ndarray
    Mc: np.ndarray
    Gc: np.ndarray

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M_o (6, 6), V_o (6,), G_o (6,) at pose and vel (6,)."""
        M, V, G = np.empty((6, 6)), np.empty(6), np.empty(6)
        kernels.terms(self.kind, self.prm, self.Mc, self.Gc, np.asarray(pose, float),
                      np.asarray(vel, float), M, V, G)
        return M, V, G


class NominalModel(Protocol):
    """What the controllers need of a nominal model: its terms, and its packed form."""

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def packed(self) -> PackedModel: ...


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

    def __post_init__(self) -> None:
        centred = tuple(self.com_offset) == (0.0, 0.0, 0.0)
        prm = np.array([self.mass, *self.inertia, *self.com_offset, self.gravity], dtype=float)
        object.__setattr__(self, "_packed", PackedModel(
            kernels.CENTRED if centred else kernels.OFFSET, prm, np.zeros((6, 6)), np.zeros(6)))

    def packed(self) -> PackedModel:
        return self._packed  # type: ignore[attr-defined]  # set in __post_init__

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M_o (6, 6), V_o (6,) = the Coriolis/centrifugal force vector, G_o (6,)."""
        return self.packed().terms(pose, vel)


@dataclass(frozen=True, eq=False)
class ConstantDynamics:
    """A model with a constant mass matrix M (6, 6) and gravity force G (6,), no Coriolis
    terms: the whole mechanism linearized at one pose (`nominal_model(..., "identified")`)."""

    M: np.ndarray
    G: np.ndarray

    def __post_init__(self) -> None:
        self.M.setflags(write=False)
        self.G.setflags(write=False)

    def packed(self) -> PackedModel:
        return PackedModel(kernels.CONSTANT, np.zeros(kernels.N_PRM), np.array(self.M),
                           np.array(self.G))

    def terms(self, pose, vel) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        return self.M, np.zeros(6), self.G

NOMINAL_MODELS = ("rigid-top", "platform", "with-handle", "identified", "estimated")


def nominal_model(desc, kind: str = "rigid-top", model_file: str | Path | None = None
                  ) -> NominalModel:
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
    - "estimated": the model `haptic-teleop identify` fitted, read from
      `model_file` (`app.model.model_file`).
    Only "identified" and "estimated" carry the legs; in the others they stay the
    uncertainty the observers absorb.
    """
    if kind == "estimated":
        from app.model.model_file import load_model

        return load_model(model_file).dynamics(desc.geometry())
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
