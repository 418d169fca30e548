"""The simulated slave side: world, robot and lidar stepped together at their own rates.

`WorldSim.step(dt)` advances the physics in sub-steps of at most
`physics_dt_s` (default 10 ms, the 100 Hz world rate) and takes a lidar scan
whenever sim time reaches the next multiple of the scan period (5 Hz), the
first at t = 0. Given the same spec, seed and sequence of calls, runs are
identical (pymunk is deterministic; the lidar noise has its own generator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from sim.errors import InputError
from sim.lidar import LaserScan, Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.robot import DiffDriveRobot, RobotConfig
from sim.world import WorldSpec, build_space, world_geometry


@dataclass(frozen=True)
class WorldSimConfig:
    """physics_dt_s: longest physics sub-step [s]; lidar_noise: add range noise."""

    physics_dt_s: float = 0.01
    robot: RobotConfig = field(default_factory=RobotConfig)
    lidar: LidarConfig = field(default_factory=LidarConfig)
    lidar_noise: bool = True

    def __post_init__(self) -> None:
        if not 0 < self.physics_dt_s <= 0.05:
            raise InputError(f"world.physics_dt_s: must be in (0, 0.05], got {self.physics_dt_s}")


class WorldSim:
    """World + robot + lidar. seed: lidar noise seed."""

    def __init__(self, spec: WorldSpec, seed: int = 0, config: WorldSimConfig | None = None):
        self.spec = spec
        self.seed = seed
        self.config = config or WorldSimConfig()
        self.geometry = world_geometry(spec)
        self.caster = RayCaster(self.geometry, self.config.lidar.range_max)
        self.lidar = Lidar(self.caster, self.config.lidar, seed)
        self._period = 1.0 / self.config.lidar.scan_rate_hz
        self.reset()

    def reset(self) -> None:
        """Back to the start pose at t = 0, stopped, counters cleared, noise reseeded."""
        self.space = build_space(self.geometry)
        self.robot = DiffDriveRobot(self.space, self.spec.start_pose, self.config.robot,
                                    far_query_m=math.hypot(*self.spec.size) + 1.0)
        self.lidar.reseed(self.seed)
        self.time = 0.0
        self._scans = 0
        self.latest_scan: LaserScan | None = None
        self.scan_pose: tuple[float, float, float] | None = None
        self._take_scan()

    def set_command(self, v: float, omega: float) -> None:
        """Wanted (v [m/s], omega [rad/s, + counter-clockwise]); limits apply in the robot."""
        self.robot.set_command(v, omega)

    def step(self, dt: float) -> None:
        """Advance sim time by dt: world step [s] (split into physics sub-steps)."""
        if not dt > 0:
            raise InputError(f"world step: dt must be > 0, got {dt}")
        if dt <= self.config.physics_dt_s:
            n, h = 1, dt
        else:
            n = math.ceil(dt / self.config.physics_dt_s - 1e-9)
            h = dt / n
        for _ in range(n):
            self.robot.step(h)
            self.time += h
            if self.time >= self._next_scan:
                self._take_scan()

    def _take_scan(self) -> None:
        pose = self.robot.pose
        self.latest_scan = self.lidar.scan(pose, stamp=self._scans * self._period,
                                           noise=self.config.lidar_noise)
        self.scan_pose = pose
        self._scans += 1
        self._next_scan = self._scans * self._period - 1e-9

    # -- what the session engine reads --------------------------------------------
    @property
    def robot_pose(self) -> tuple[float, float, float]:
        """(x [m], y [m], yaw [rad]) world frame."""
        return self.robot.pose

    @property
    def robot_velocity(self) -> tuple[float, float]:
        """(v [m/s], omega [rad/s]) as the robot actually moves."""
        return self.robot.velocity

    @property
    def command(self) -> tuple[float, float]:
        return self.robot.command

    @property
    def collisions(self) -> int:
        return self.robot.collisions

    @property
    def clearance(self) -> float:
        """Current clearance [m] of the robot's disc (exact up to the robot's horizon)."""
        return self.robot.clearance

    @property
    def min_clearance(self) -> float:
        return self.robot.min_clearance
