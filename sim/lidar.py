"""An LDS-01-like 2D lidar (TurtleBot3 Burger) and its `LaserScan` value.

Beams: 360 over [0, 2 pi) at exactly 1 deg, counter-clockwise from the
sensor's +x (forward), as the ROS driver publishes them. Each reading is the
true range (vectorized caster, equal to pymunk segment queries) plus Gaussian
noise (sigma 0.01 m, as the TurtleBot3 Gazebo model), rounded to 1 mm (the
LDS-01 reports whole millimetres). Readings above `range_max` or with no
return are `+inf`, readings below `range_min` are `-inf` (REP 117: "too
close to measure"); with the Burger's sensor 32 mm behind the disc centre,
objects touching the rear are that close.

All beams of a scan are taken at one instant (the robot's pose at the scan
time); `time_increment` is therefore 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from sim.errors import InputError
from sim.raycast import RayCaster


@dataclass(frozen=True)
class LidarConfig:
    """Sensor parameters. Lengths [m], rates [Hz], mount in the robot frame."""

    beams: int = 360
    range_min: float = 0.12
    range_max: float = 3.5
    scan_rate_hz: float = 5.0
    noise_std_m: float = 0.01        # Gaussian range noise sigma [m]; 0 = noise free
    quantization_m: float = 0.001    # reading resolution [m]; 0 = none
    mount_x_m: float = -0.032        # sensor position in the robot frame [m] (Burger base_scan)
    mount_y_m: float = 0.0
    mount_yaw_rad: float = 0.0

    def __post_init__(self) -> None:
        if self.beams < 1:
            raise InputError(f"lidar.beams: must be >= 1, got {self.beams}")
        if not 0 <= self.range_min < self.range_max:
            raise InputError(f"lidar.range_min: must be in [0, range_max), got "
                                f"{self.range_min:g} (range_max {self.range_max:g})")
        if self.scan_rate_hz <= 0:
            raise InputError(f"lidar.scan_rate_hz: must be > 0, got {self.scan_rate_hz:g}")
        if self.noise_std_m < 0 or self.quantization_m < 0:
            raise InputError("lidar.noise_std_m and lidar.quantization_m: must be >= 0")

    @property
    def angle_increment(self) -> float:
        """Beam spacing [rad]: 2 pi / beams (exactly 1 deg for 360 beams)."""
        return 2.0 * math.pi / self.beams

    @property
    def angles(self) -> np.ndarray:
        """Beam angles [rad] in the sensor frame, 0 .. 2 pi - increment."""
        return np.arange(self.beams) * self.angle_increment

    def sensor_pose(self, robot_pose) -> tuple[float, float, float]:
        """Sensor pose (x, y, yaw) world frame, from the robot pose (x, y, yaw) world frame."""
        x, y, yaw = robot_pose
        c, s = math.cos(yaw), math.sin(yaw)
        return (x + c * self.mount_x_m - s * self.mount_y_m,
                y + s * self.mount_x_m + c * self.mount_y_m,
                yaw + self.mount_yaw_rad)


@dataclass(frozen=True, eq=False)
class LaserScan:
    """One scan, with the field names of ROS `sensor_msgs/LaserScan`.

    stamp [s] sim time of the scan; angles [rad] counter-clockwise in the
    sensor frame, 0 = forward; time_increment, scan_time [s]; range_min,
    range_max [m]; ranges [m] (read-only, float64; +inf no return, -inf too
    close). `sensor_offset` (x [m], y [m], yaw [rad]) is the sensor's mount in
    the robot frame, standing in for the ROS tf of `frame_id`.
    """

    stamp: float
    angle_min: float
    angle_max: float
    angle_increment: float
    time_increment: float
    scan_time: float
    range_min: float
    range_max: float
    ranges: np.ndarray
    intensities: np.ndarray = field(default_factory=lambda: np.zeros(0))
    frame_id: str = "base_scan"
    sensor_offset: tuple[float, float, float] = (0.0, 0.0, 0.0)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles [rad] in the sensor frame."""
        return self.angle_min + np.arange(len(self.ranges)) * self.angle_increment

    def to_json_dict(self) -> dict:
        """The scan as JSON-ready values; `null` for readings out of range."""
        return {
            "stamp": self.stamp,
            "angle_min": self.angle_min,
            "angle_max": self.angle_max,
            "angle_increment": self.angle_increment,
            "time_increment": self.time_increment,
            "scan_time": self.scan_time,
            "range_min": self.range_min,
            "range_max": self.range_max,
            "ranges": [float(r) if math.isfinite(r) else None for r in self.ranges],
        }


class Lidar:
    """Takes `LaserScan`s of a fixed world; noise drawn from its own seeded generator."""

    def __init__(self, caster: RayCaster, config: LidarConfig | None = None,
                 seed: int | None = 0) -> None:
        self.config = config or LidarConfig()
        if caster.max_range < self.config.range_max:
            raise InputError("lidar: the ray caster's max_range is below lidar.range_max")
        self.caster = caster
        self.rng = np.random.default_rng(seed)
        angles = self.config.angles
        self._base_dirs = np.stack([np.cos(angles), np.sin(angles)], axis=1)

    def reseed(self, seed: int | None) -> None:
        self.rng = np.random.default_rng(seed)

    def true_ranges(self, robot_pose) -> np.ndarray:
        """Noise-free, unquantized distances [m] from the sensor, `inf` for no hit."""
        sx, sy, syaw = self.config.sensor_pose(robot_pose)
        c, s = math.cos(syaw), math.sin(syaw)
        rot = np.array([[c, s], [-s, c]])              # row vectors: dir @ rot = R(yaw) dir
        return self.caster.cast((sx, sy), self._base_dirs @ rot)

    def scan(self, robot_pose, stamp: float = 0.0, noise: bool = True) -> LaserScan:
        """One scan from the robot at `robot_pose` (x, y, yaw) world frame, sim time `stamp` [s]."""
        cfg = self.config
        r = self.true_ranges(robot_pose)
        if noise and cfg.noise_std_m > 0:
            r += self.rng.normal(0.0, cfg.noise_std_m, size=r.shape)
        if cfg.quantization_m > 0:
            r *= 1.0 / cfg.quantization_m
            np.round(r, out=r)
            r *= cfg.quantization_m
        r[r > cfg.range_max] = np.inf
        r[r < cfg.range_min] = -np.inf
        r.setflags(write=False)
        return LaserScan(
            stamp=float(stamp),
            angle_min=0.0,
            angle_max=(cfg.beams - 1) * cfg.angle_increment,
            angle_increment=cfg.angle_increment,
            time_increment=0.0,
            scan_time=1.0 / cfg.scan_rate_hz,
            range_min=cfg.range_min,
            range_max=cfg.range_max,
            ranges=r,
            sensor_offset=(cfg.mount_x_m, cfg.mount_y_m, cfg.mount_yaw_rad),
        )
