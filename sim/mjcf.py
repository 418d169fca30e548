"""MJCF of the 6-UPS Stewart device, generated from a device description.

Structure (docs/device.md): a free platform body carrying the
F/T sensor body and, above the sensing site, the handle as a joint-less child
(so MuJoCo's `force`/`torque` sensors see the handle's load); per leg a housing
on two hinges at the base joint (the universal joint), a rod on a slide, and a
`connect` equality from the rod tip to the platform joint (the spherical
joint). Loop closures are stiff (solref 2 ms, solimp 0.9999) so the legs stay
joined to within a micrometre; contacts are off; the step is 1 ms.

The description is duck-typed (`app.devices.description.DeviceDescription` fits; `payload`
"haptic" or "bare" selects what rides on the platform):
sim/ never imports app/.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from typing import Any

import numpy as np

from sim.rotation import quat_from_rpy, rotation

TIMESTEP = 0.001  # [s]
SENSOR_RADIUS = 0.04  # drawn radius of the F/T sensor body [m]


def leg_frame_quat(u: np.ndarray) -> np.ndarray:
    """Quaternion (w, x, y, z) of the minimal rotation taking +z onto the unit vector u."""
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(z, u)
    s, c = np.linalg.norm(axis), float(z @ u)
    if s < 1e-12:
        return np.array([1.0, 0.0, 0.0, 0.0])
    angle = math.atan2(s, c)
    return np.concatenate([[math.cos(angle / 2)], math.sin(angle / 2) * axis / s])


def home_leg_directions(desc: Any) -> tuple[np.ndarray, np.ndarray]:
    """Unit leg directions (6, 3) and leg lengths (6,) at the home pose."""
    home = np.asarray(desc.home_pose, float)
    tips = home[:3] + desc.platform_joints @ rotation(home[3:]).T
    legs = tips - desc.base_joints
    lengths = np.linalg.norm(legs, axis=1)
    return legs / lengths[:, None], lengths


def _v(values) -> str:
    return " ".join(f"{float(v):.9g}" for v in values)


def _g(value: float) -> str:
    return f"{float(value):.9g}"


def build_mjcf(desc: Any, timestep: float = TIMESTEP) -> str:
    """MJCF text of the device at its home pose (legs at their home lengths).

    Built as an element tree and serialised by `xml.etree.ElementTree`, so any
    text in the description (the device name) is escaped, never spliced in.
    """
    root = ET.Element("mujoco", model=str(desc.name))
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    option = ET.SubElement(root, "option", timestep=f"{timestep:g}", integrator="implicitfast",
                           solver="Newton", iterations="50", tolerance="1e-10")
    ET.SubElement(option, "flag", contact="disable")
    ET.SubElement(ET.SubElement(root, "default"), "geom", contype="0", conaffinity="0")
    ET.SubElement(ET.SubElement(root, "visual"), "global", offwidth="1280", offheight="800")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0 0 1.5", dir="0 0 -1")
    base_radius = float(np.max(np.linalg.norm(desc.base_joints[:, :2], axis=1)))
    ET.SubElement(world, "geom", name="base", type="cylinder",
                  size=f"{base_radius + 0.02:.4f} 0.005", pos="0 0 -0.005",
                  rgba="0.3 0.3 0.35 1", mass="0")
    _add_platform(world, desc)
    _add_legs(world, desc)
    equality = ET.SubElement(root, "equality")
    for i in range(6):
        ET.SubElement(equality, "connect", name=f"joint{i}", site1=f"tip{i}", site2=f"pj{i}",
                      solref="0.002 1", solimp="0.9999 0.9999 0.001 0.5 2")
    actuator = ET.SubElement(root, "actuator")
    f_max = desc.actuator.max_force
    for i in range(6):
        ET.SubElement(actuator, "motor", name=f"leg{i}", joint=f"slide{i}", gear="1",
                      ctrlrange=f"{_g(-f_max)} {_g(f_max)}")
    _add_ft_sensor(root)
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="unicode") + "\n"


def _add_platform(world: ET.Element, desc: Any) -> None:
    """The free platform with its joint sites and the payload (sensor and handle) on top."""
    home = np.asarray(desc.home_pose, float)
    plat_radius = float(np.max(np.linalg.norm(desc.platform_joints[:, :2], axis=1)))
    platform = ET.SubElement(world, "body", name="platform", pos=_v(home[:3]),
                             quat=_v(quat_from_rpy(home[3:])))
    ET.SubElement(platform, "freejoint", name="platform")
    ET.SubElement(platform, "inertial", pos="0 0 0", mass=_g(desc.platform_mass),
                  diaginertia=_v(desc.platform_inertia))
    ET.SubElement(platform, "geom", name="platform", type="cylinder",
                  size=f"{plat_radius + 0.01:.4f} 0.003", mass="0", rgba="0.7 0.7 0.75 1")
    for i, b in enumerate(desc.platform_joints):
        ET.SubElement(platform, "site", name=f"pj{i}", pos=_v(b), size="0.004")
    _add_payload(platform, desc)


def _add_payload(platform: ET.Element, desc: Any) -> None:
    """F/T sensor body and, above the sensing site `ft`, the joint-less handle.

    With `desc.payload == "bare"` (the thesis's simulated platform) neither is
    there: only a massless `handle` body holding the `ft` site, so the sensor
    reads zero and an applied hand wrench still reaches the platform.
    """
    sen, han = desc.sensor, desc.handle
    if desc.payload == "bare":
        handle = ET.SubElement(platform, "body", name="handle", pos=f"0 0 {_g(sen.height)}")
        ET.SubElement(handle, "site", name="ft", size="0.006")
        return
    sensor = ET.SubElement(platform, "body", name="sensor", pos=f"0 0 {_g(sen.height / 2)}")
    ET.SubElement(sensor, "geom", name="sensor", type="cylinder",
                  size=f"{SENSOR_RADIUS} {_g(sen.height / 2)}", mass=_g(sen.mass),
                  rgba="0.2 0.2 0.2 1")
    handle = ET.SubElement(platform, "body", name="handle", pos=f"0 0 {_g(sen.height)}")
    ET.SubElement(handle, "site", name="ft", size="0.006")
    ET.SubElement(handle, "inertial", pos=f"0 0 {_g(han.com_height)}", mass=_g(han.mass),
                  diaginertia=_v(_rod_inertia(han.mass, 2 * han.com_height, 0.012)))
    ET.SubElement(handle, "geom", name="handle", type="capsule",
                  fromto=f"0 0 0.004 0 0 {_g(2 * han.com_height)}", size="0.012", mass="0",
                  rgba="0.9 0.5 0.1 1")


def _add_legs(world: ET.Element, desc: Any) -> None:
    """Per leg: housing on two hinges (universal joint), rod on a slide, tip site."""
    act = desc.actuator
    dirs, lengths = home_leg_directions(desc)
    housing_len = 2 * act.housing_com
    for i, (a, u, d) in enumerate(zip(desc.base_joints, dirs, lengths)):
        lo, hi = act.min_length - d, act.max_length - d
        housing = ET.SubElement(world, "body", name=f"housing{i}", pos=_v(a),
                                quat=_v(leg_frame_quat(u)))
        ET.SubElement(housing, "joint", name=f"u{i}x", type="hinge", axis="1 0 0")
        ET.SubElement(housing, "joint", name=f"u{i}y", type="hinge", axis="0 1 0")
        ET.SubElement(housing, "inertial", pos=f"0 0 {_g(act.housing_com)}",
                      mass=_g(act.housing_mass),
                      diaginertia=_v(_rod_inertia(act.housing_mass, housing_len, 0.012)))
        ET.SubElement(housing, "geom", name=f"housing{i}", type="capsule",
                      fromto=f"0 0 0.01 0 0 {_g(housing_len)}", size="0.011", mass="0",
                      rgba="0.25 0.45 0.8 1")
        rod = ET.SubElement(housing, "body", name=f"rod{i}")
        ET.SubElement(rod, "joint", name=f"slide{i}", type="slide", axis="0 0 1",
                      range=f"{_g(lo)} {_g(hi)}")
        ET.SubElement(rod, "inertial", pos=f"0 0 {_g(d - act.rod_com)}", mass=_g(act.rod_mass),
                      diaginertia=_v(_rod_inertia(act.rod_mass, 2 * act.rod_com, 0.004)))
        ET.SubElement(rod, "geom", name=f"rod{i}", type="capsule",
                      fromto=f"0 0 {_g(d - 2 * act.rod_com)} 0 0 {_g(d)}", size="0.004",
                      mass="0", rgba="0.8 0.8 0.85 1")
        ET.SubElement(rod, "site", name=f"tip{i}", pos=f"0 0 {_g(d)}", size="0.004")


def _add_ft_sensor(root: ET.Element) -> None:
    sensor = ET.SubElement(root, "sensor")
    ET.SubElement(sensor, "force", name="ft_force", site="ft")
    ET.SubElement(sensor, "torque", name="ft_torque", site="ft")


def _rod_inertia(mass: float, length: float, radius: float) -> tuple[float, float, float]:
    """Principal inertia of a solid cylinder along z about its COM [kg m^2]."""
    ixx = mass * (3 * radius**2 + length**2) / 12
    return (ixx, ixx, mass * radius**2 / 2)
