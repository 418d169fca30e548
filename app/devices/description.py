"""The device description file: geometry, masses, actuator and sensor of a Stewart device.

`DeviceDescription.default()` is the thesis device shipped in
`app/data/thesis_device.toml`; users pass their own with `--device-file`.
Lengths in metres, masses in kg, forces in N, legs in thesis order 1..6.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, replace
from importlib import resources
from pathlib import Path

import numpy as np

from app.model.kinematics import StewartGeometry
from sim.table import Table, load_toml

# Physical ranges of a desktop haptic device: each field's message states its range.
MAX_SIZE_M = 2.0         # joint coordinates, lengths, heights [m]
MIN_LENGTH_M = 1e-3      # stroke and leg length [m]
MIN_MASS_KG, MAX_MASS_KG = 1e-3, 50.0  # moving parts [kg]
MAX_INERTIA = 10.0       # principal inertia [kg m^2]
MAX_FORCE_N = 1e4        # actuator forces, sensor resolution and noise [N]
MAX_CAPACITY = 1e5       # F/T sensor range [N, N m]
NAME_PATTERN = re.compile(r"[^\x00-\x1f\x7f]{1,64}")  # printable: it goes into the MJCF


@dataclass(frozen=True)
class ActuatorSpec:
    model: str
    stroke: float             # usable stroke [m]
    mid_stroke_length: float  # pin-to-pin length at mid-stroke [m]
    housing_mass: float       # [kg]
    housing_com: float        # housing COM from the universal joint [m]
    rod_mass: float           # [kg]
    rod_com: float            # rod COM back from the spherical joint [m]
    rated_force: float        # [N]
    max_force: float          # [N]
    position_counts: int      # position resolution over the stroke

    @property
    def min_length(self) -> float:
        return self.mid_stroke_length - self.stroke / 2

    @property
    def max_length(self) -> float:
        return self.mid_stroke_length + self.stroke / 2


@dataclass(frozen=True)
class SensorSpec:
    model: str
    mass: float                            # sensor body on the platform [kg]
    height: float                          # sensing site above the platform centre [m]
    force_resolution: float                # [N per count]
    torque_resolution: float               # [N m per count]
    force_capacity: tuple[float, float, float]   # [N]
    torque_capacity: tuple[float, float, float]  # [N m]
    force_noise: float                     # std [N]
    torque_noise: float                    # std [N m]


@dataclass(frozen=True)
class HandleSpec:
    mass: float        # [kg]
    com_height: float  # COM above the sensing site [m]


PAYLOADS = ("haptic", "bare")  # on the platform: F/T sensor and handle, or nothing


@dataclass(frozen=True)
class DeviceDescription:
    """A Stewart device. payload: "haptic" (the F/T sensor body and handle ride on the
    platform, as on our device) or "bare" (the platform alone, as the thesis simulated
    it; the sensor and handle tables are still read but carry no mass)."""

    name: str
    base_joints: np.ndarray       # (6, 3) a_i in the base frame [m]
    platform_joints: np.ndarray   # (6, 3) b_i in the platform frame [m]
    home_pose: np.ndarray         # (6,) [px, py, pz, roll, pitch, yaw]
    platform_mass: float          # [kg]
    platform_inertia: np.ndarray  # (3,) principal inertia about the centre [kg m^2]
    actuator: ActuatorSpec
    sensor: SensorSpec
    handle: HandleSpec
    source: str = "<default>"
    payload: str = "haptic"

    def with_payload(self, payload: str) -> DeviceDescription:
        """This device with `payload` ("haptic" or "bare") on the platform."""
        if payload not in PAYLOADS:
            raise ValueError(f"payload must be one of {', '.join(PAYLOADS)}, got {payload!r}")
        return replace(self, payload=payload)

    def geometry(self) -> StewartGeometry:
        """The kinematics of this device: joints, stroke and home pose."""
        return StewartGeometry(self.base_joints, self.platform_joints, self.actuator.min_length,
                               self.actuator.max_length, self.home_pose)

    @staticmethod
    def default() -> DeviceDescription:
        ref = resources.files("app") / "data" / "thesis_device.toml"
        with resources.as_file(ref) as path:
            return DeviceDescription.from_file(path)

    @staticmethod
    def from_file(path: str | Path) -> DeviceDescription:
        return parse_device(load_toml(path))


def parse_device(doc: Table) -> DeviceDescription:
    geo = doc.table("geometry")
    base = np.array(geo.matrix("base_joints", 6, 3, min=-MAX_SIZE_M, max=MAX_SIZE_M, unit="m"))
    plat = np.array(geo.matrix("platform_joints", 6, 3, min=-MAX_SIZE_M, max=MAX_SIZE_M,
                               unit="m"))
    home = np.array(geo.vector("home_pose", 6, min=-MAX_SIZE_M, max=MAX_SIZE_M,
                               unit="m (x, y, z) and rad (roll, pitch, yaw)"))
    for i, axis in enumerate(("roll", "pitch", "yaw"), start=3):
        if abs(home[i]) > math.pi / 2:
            raise geo.error(f"home_pose[{i}]", f"{axis} must be in [-pi/2, pi/2] rad (1.5708), "
                            f"got {home[i]:g}")
    geo.finish()

    pl = doc.table("platform")
    mass = pl.number("mass", min=MIN_MASS_KG, max=MAX_MASS_KG, unit="kg")
    inertia = np.array(pl.vector("inertia", 3, min=0.0, max=MAX_INERTIA, unit="kg m^2"))
    if np.any(inertia <= 0):
        raise pl.error("inertia", "principal inertias must be > 0")
    ixx, iyy, izz = inertia
    if ixx + iyy < izz or ixx + izz < iyy or iyy + izz < ixx:
        raise pl.error("inertia", "violates the triangle inequality (no rigid body has it)")
    pl.finish()

    ac = doc.table("actuator")
    actuator = ActuatorSpec(
        model=ac.string("model"),
        stroke=ac.number("stroke", min=MIN_LENGTH_M, max=MAX_SIZE_M, unit="m"),
        mid_stroke_length=ac.number("mid_stroke_length", min=MIN_LENGTH_M, max=MAX_SIZE_M,
                                    unit="m"),
        housing_mass=ac.number("housing_mass", min=MIN_MASS_KG, max=MAX_MASS_KG, unit="kg"),
        housing_com=ac.number("housing_com", min=0.0, max=MAX_SIZE_M, unit="m"),
        rod_mass=ac.number("rod_mass", min=MIN_MASS_KG, max=MAX_MASS_KG, unit="kg"),
        rod_com=ac.number("rod_com", min=0.0, max=MAX_SIZE_M, unit="m"),
        rated_force=ac.number("rated_force", positive=True, max=MAX_FORCE_N, unit="N"),
        max_force=ac.number("max_force", positive=True, max=MAX_FORCE_N, unit="N"),
        position_counts=ac.integer("position_counts", min=2, max=2**24),
    )
    if actuator.stroke >= actuator.mid_stroke_length:
        raise ac.error("stroke", "must be shorter than mid_stroke_length "
                       f"({actuator.stroke:g} >= {actuator.mid_stroke_length:g} m)")
    if actuator.max_force < actuator.rated_force:
        raise ac.error("max_force", f"must be >= rated_force ({actuator.rated_force:g} N)")
    ac.finish()

    se = doc.table("sensor")
    sensor = SensorSpec(
        model=se.string("model"),
        mass=se.number("mass", min=0.0, max=MAX_MASS_KG, unit="kg"),
        height=se.number("height", min=0.0, max=MAX_SIZE_M, unit="m"),
        force_resolution=se.number("force_resolution", positive=True, max=MAX_FORCE_N,
                                   unit="N per count"),
        torque_resolution=se.number("torque_resolution", positive=True, max=MAX_FORCE_N,
                                    unit="N m per count"),
        force_capacity=_positive_vector(se, "force_capacity", "N"),
        torque_capacity=_positive_vector(se, "torque_capacity", "N m"),
        force_noise=se.number("force_noise", min=0.0, max=MAX_FORCE_N, unit="N"),
        torque_noise=se.number("torque_noise", min=0.0, max=MAX_FORCE_N, unit="N m"),
    )
    se.finish()

    ha = doc.table("handle")
    handle = HandleSpec(mass=ha.number("mass", min=MIN_MASS_KG, max=MAX_MASS_KG, unit="kg"),
                        com_height=ha.number("com_height", min=0.0, max=MAX_SIZE_M, unit="m"))
    ha.finish()
    name = doc.string("name")
    if not NAME_PATTERN.fullmatch(name):
        raise doc.error("name", f"must be 1 to 64 printable characters, got {name!r}")
    payload = doc.string("payload", "haptic", choices=PAYLOADS)
    doc.finish()

    desc = DeviceDescription(
        name=name, base_joints=base, platform_joints=plat, home_pose=home,
        platform_mass=mass, platform_inertia=inertia, actuator=actuator,
        sensor=sensor, handle=handle, source=doc.source, payload=payload,
    )
    _check_geometry(desc, geo)
    return desc


def _positive_vector(t: Table, key: str, unit: str) -> tuple[float, float, float]:
    v = t.vector(key, 3, min=0.0, max=MAX_CAPACITY, unit=unit)
    if min(v) <= 0:
        raise t.error(key, "capacities must be > 0")
    return v


def _check_geometry(desc: DeviceDescription, geo: Table) -> None:
    """Reject geometries no device can have: coincident joints, home out of stroke, singular."""
    for key, pts in (("base_joints", desc.base_joints), ("platform_joints", desc.platform_joints)):
        d = np.linalg.norm(pts[:, None, :] - pts[None, :, :], axis=-1) + np.eye(6)
        i, j = np.unravel_index(np.argmin(d), d.shape)
        if d[i, j] < 1e-4:
            raise geo.error(key, f"joints of legs {i + 1} and {j + 1} coincide")
    geometry = desc.geometry()
    lengths = geometry.leg_lengths(desc.home_pose)
    lo, hi = desc.actuator.min_length, desc.actuator.max_length
    for leg, length in enumerate(lengths):
        if not lo <= length <= hi:
            raise geo.error("home_pose", f"leg {leg + 1} would be {length * 1000:.1f} mm long "
                            f"at home, outside the stroke {lo * 1000:.1f}..{hi * 1000:.1f} mm")
    cond = np.linalg.cond(geometry.jacobian(desc.home_pose))
    if not np.isfinite(cond) or cond > 1e6:
        raise geo.error("platform_joints", f"the device is singular at home (Jacobian condition "
                        f"number {cond:.3g}); check the joint coordinates and leg pairing")
