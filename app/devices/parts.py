"""Sizes of the drawn parts: the device's from its description, the robot's from the Burger.

One home for the dimensions the meshes are built from (`web_assets/make_meshes.py`),
that the scene places them with (`app.scene.view`) and that the MCAP frames use
(`/tf`). Everything that the description gives comes from it: plate outlines
from the joint positions, housing and rod lengths from the stroke, the sensor's
height. What it does not give (cross-sections, the knob) are drawing constants
here, chosen after the datasheets. Lengths in metres.

Part frames (each mesh's own origin):
- base plate: base frame {O}, plate top at z = 0, below it;
- housing: origin at the universal joint a_i, along +z, `housing_length` long;
- rod: origin at the spherical joint b_i, along -z (towards a_i), `rod_length` long;
- platform: platform frame {P}, plate from z = 0 up to `PLATFORM_THICKNESS_M`;
- sensor: on the platform plate, up to the sensing site at `sensor.height`;
- handle: from the sensing site up, `HANDLE_LENGTH_M` long.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.devices.description import DeviceDescription
from sim.robot import RobotConfig

BASE_THICKNESS_M = 0.012
PLATFORM_THICKNESS_M = 0.008
PLATE_MARGIN_M = 0.015          # plate outline beyond the joints
HOUSING_WIDTH_M = 0.030         # MightyZap 12Lf body cross-section (width x depth)
HOUSING_DEPTH_M = 0.022
ROD_RADIUS_M = 0.005
ROD_END_M = 0.020               # rod beyond the housing at the shortest leg
SENSOR_DIAMETER_M = 0.080       # RFT80: 80 mm body
HANDLE_RADIUS_M = 0.012
HANDLE_LENGTH_M = 0.070
# TurtleBot3 Burger-like robot (real size [m]; the scene draws it at the world's scale)
ROBOT_RADIUS_M = RobotConfig().radius_m   # the simulated robot's disc (sim.robot)
WHEEL_TRACK_M = RobotConfig().wheel_separation_m   # between the wheels' centre planes
WHEEL_RADIUS_M = 0.033          # drawn only: the simulated robot drives by wheel rim speeds
ROBOT_HEIGHT_M = 0.192
LASER_HEIGHT_M = 0.172          # lidar beam plane above the floor


@dataclass(frozen=True)
class DeviceParts:
    """Mesh dimensions for one device description [m]."""

    base_outline: np.ndarray      # (n, 2) convex outline of the base plate, base frame
    platform_outline: np.ndarray  # (n, 2) of the platform plate, platform frame
    housing_length: float         # universal joint to the housing's far end
    rod_length: float             # spherical joint back to the rod's inner end
    sensor_height: float          # platform plate top to the sensing site
    sensor_diameter: float
    handle_length: float
    handle_radius: float

    @staticmethod
    def of(desc: DeviceDescription) -> DeviceParts:
        a = desc.actuator
        housing = a.min_length - ROD_END_M
        return DeviceParts(
            base_outline=plate_outline(desc.base_joints, PLATE_MARGIN_M),
            platform_outline=plate_outline(desc.platform_joints, PLATE_MARGIN_M),
            housing_length=housing,
            # reaches into the housing at the longest leg: never seen to come apart
            rod_length=a.max_length - housing + ROD_END_M,
            sensor_height=desc.sensor.height - PLATFORM_THICKNESS_M,
            sensor_diameter=SENSOR_DIAMETER_M, handle_length=HANDLE_LENGTH_M,
            handle_radius=HANDLE_RADIUS_M)


def plate_outline(joints: np.ndarray, margin: float) -> np.ndarray:
    """The joints' convex hexagon (sorted by angle), pushed out radially by `margin` [m]."""
    xy = np.asarray(joints, float)[:, :2]
    xy = xy[np.argsort(np.arctan2(xy[:, 1], xy[:, 0]))]
    r = np.linalg.norm(xy, axis=1, keepdims=True)
    return xy * (1.0 + margin / r)
