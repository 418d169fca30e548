"""A scripted pilot: pure pursuit along the world's route, as a wanted handle position.

The path runs from the start pose through the route's waypoints to the goal
(straight to the goal when there are none). Each call, with the robot pose:

1. progress: the segment being followed advances once the robot's projection
   passes its end or the next segment is nearer (never goes back);
2. lookahead point: `lookahead_m` of path length ahead of that projection
   (`careless_lookahead_m` for a careless pilot: it aims farther and cuts
   corners, as a hurried operator does);
3. pure pursuit: alpha = bearing of the lookahead point in the robot frame,
   L = its distance; omega = 2 v_cruise sin(alpha) / L, v = v_cruise
   max(0, cos alpha) (slows, and turns in place, when facing away);
4. near the goal, v <= goal_gain * distance to the goal (stops in it);
5. careful = true: v is also scaled down for obstacles ahead seen in the
   latest scan (returns in the robot's swept corridor, re-expressed in the
   current pose), to `min_speed_fraction` at `stop_distance_m` of clearance
   ahead, and the pilot steers away from returns close beside it; careless
   pilots ignore the scan.

`wanted_velocity` gives (v, omega); `wanted_handle` turns it into a handle
position [m] through the mapping's inverse, for the virtual hand to push to.
The robot's figures (disc radius, top speed) are the mapping's `RobotConfig`,
the robot the run drives; the pilot keeps no copy.
Pure: `PilotState` in, values and the next state out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.errors import InputError
from app.teleop.mapping import HandleMapping
from sim.lidar import LaserScan
from sim.robot import RobotConfig


@dataclass(frozen=True)
class PilotConfig:
    """Distances [m], speeds [m/s]; clearances from the robot's disc edge."""

    careful: bool = True
    cruise_speed: float | None = None     # None: the robot's top speed v_max
    lookahead_m: float = 0.4              # careful pilots aim this far ahead on the path
    careless_lookahead_m: float = 1.0     # careless ones aim farther, cutting corners
    goal_gain: float = 1.0                # [1/s]: v <= goal_gain * distance to goal
    corridor_margin_m: float = 0.05       # swept corridor half-width = radius + margin
    slow_distance_m: float = 0.6          # careful: full speed above this clearance ahead
    stop_distance_m: float = 0.1          # careful: slowest at or below this clearance
    min_speed_fraction: float = 0.2
    side_distance_m: float = 0.15         # careful: steer away from returns closer than this
    side_gain: float = 2.0                # [rad/s] at zero side clearance

    def __post_init__(self) -> None:
        if self.cruise_speed is not None and not self.cruise_speed > 0:
            raise InputError(f"operator.cruise_speed: must be > 0, got {self.cruise_speed!r}")
        for name in ("lookahead_m", "careless_lookahead_m", "goal_gain", "slow_distance_m"):
            if not getattr(self, name) > 0:
                raise InputError(f"operator.{name}: must be > 0, got {getattr(self, name)!r}")
        if not 0 <= self.stop_distance_m < self.slow_distance_m:
            raise InputError("operator.stop_distance_m: must be in [0, slow_distance_m), got "
                             f"{self.stop_distance_m!r}")
        if not 0 < self.min_speed_fraction <= 1:
            raise InputError("operator.min_speed_fraction: must be in (0, 1], got "
                             f"{self.min_speed_fraction!r}")


@dataclass(frozen=True)
class PilotState:
    """segment: index of the path segment being followed."""

    segment: int = 0


def path_of(spec) -> np.ndarray:
    """The pilot's path (n, 2) [m]: start position, waypoints, goal."""
    return np.array([spec.start_pose[:2], *spec.route()], dtype=float)


def _project(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    e = b - a
    den = float(e @ e)
    return 0.0 if den == 0.0 else float((p - a) @ e) / den


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    t = min(max(_project(p, a, b), 0.0), 1.0)
    return float(np.hypot(*(p - (a + t * (b - a)))))


def _lookahead_point(path: np.ndarray, seg: int, p: np.ndarray, dist: float) -> np.ndarray:
    """The point `dist` of path length ahead of p's projection on segment seg."""
    a, b = path[seg], path[seg + 1]
    t = min(max(_project(p, a, b), 0.0), 1.0)
    here = a + t * (b - a)
    left = dist
    for k in range(seg, len(path) - 1):
        start = here if k == seg else path[k]
        end = path[k + 1]
        length = float(np.hypot(*(end - start)))
        if length >= left:
            return start + (end - start) * (left / length)
        left -= length
    return path[-1]


def _scan_points_world(scan: LaserScan, scan_pose) -> tuple[np.ndarray, np.ndarray]:
    """(x, y) [m] of a scan's returns in the world frame; too close = at range_min. The
    last scan's are kept: the lidar turns at 5 Hz, the pilot looks at 100 Hz."""
    key = (scan, tuple(scan_pose))
    if _world_points[0] is not None and _world_points[0][0] is scan \
            and _world_points[0][1] == key[1]:
        return _world_points[1]
    r = np.where(np.asarray(scan.ranges) == -np.inf, scan.range_min, scan.ranges)
    ok = np.isfinite(r)
    ox, oy, oyaw = scan.sensor_offset
    x, y, yaw = scan_pose
    c, s = math.cos(yaw), math.sin(yaw)
    sx, sy = x + c * ox - s * oy, y + s * ox + c * oy
    a = scan.angles[ok] + yaw + oyaw
    points = (sx + r[ok] * np.cos(a), sy + r[ok] * np.sin(a))
    _world_points[:] = [key, points]
    return points


_world_points: list = [None, None]


def _scan_points_robot(scan: LaserScan, scan_pose, robot_pose) -> np.ndarray:
    """Returns (n, 2) of a scan in the current robot frame [m]; too close = at range_min."""
    px, py = _scan_points_world(scan, scan_pose)
    wx = px - robot_pose[0]
    wy = py - robot_pose[1]
    c, s = math.cos(robot_pose[2]), math.sin(robot_pose[2])
    return np.stack([c * wx + s * wy, c * wy - s * wx], axis=1)


def pilot_step(config: PilotConfig, path: np.ndarray, state: PilotState, robot_pose,
               scan: LaserScan | None = None, scan_pose=None, *, robot: RobotConfig
               ) -> tuple[tuple[float, float], PilotState]:
    """((v [m/s], omega [rad/s]) wanted, next state) for `robot` at `robot_pose`."""
    p = np.array(robot_pose[:2], dtype=float)
    yaw = float(robot_pose[2])
    seg = state.segment
    # Advance past a segment's end, or once the next segment is nearer (cut corners).
    while seg < len(path) - 2 and (
            _project(p, path[seg], path[seg + 1]) >= 1.0
            or _segment_distance(p, path[seg + 1], path[seg + 2])
            < _segment_distance(p, path[seg], path[seg + 1])):
        seg += 1
    lookahead = config.lookahead_m if config.careful else config.careless_lookahead_m
    target = _lookahead_point(path, seg, p, lookahead)
    d = target - p
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = c * d[0] + s * d[1], c * d[1] - s * d[0]
    reach = math.hypot(lx, ly)
    if reach < 1e-9:
        return (0.0, 0.0), PilotState(seg)
    alpha = math.atan2(ly, lx)
    cruise = robot.v_max if config.cruise_speed is None else config.cruise_speed
    v = cruise * max(0.0, math.cos(alpha))
    omega = 2.0 * cruise * math.sin(alpha) / max(reach, 1e-3)
    v = min(v, config.goal_gain * float(np.hypot(*(path[-1] - p))))

    if config.careful and scan is not None and scan_pose is not None:
        pts = _scan_points_robot(scan, scan_pose, robot_pose)
        r0 = robot.radius_m
        ahead = (pts[:, 0] > 0.0) & (np.abs(pts[:, 1]) < r0 + config.corridor_margin_m)
        if ahead.any():
            gap = float(pts[ahead, 0].min()) - r0
            span = config.slow_distance_m - config.stop_distance_m
            frac = min(max((gap - config.stop_distance_m) / span, 0.0), 1.0)
            v *= config.min_speed_fraction + (1.0 - config.min_speed_fraction) * frac
        dist = np.hypot(pts[:, 0], pts[:, 1]) - r0
        side = (dist < config.side_distance_m) & (pts[:, 0] > -r0)
        if side.any():
            k = int(np.argmin(np.where(side, dist, np.inf)))
            push = (config.side_distance_m - max(float(dist[k]), 0.0)) / config.side_distance_m
            omega -= math.copysign(config.side_gain * push, pts[k, 1])
    return (v, omega), PilotState(seg)


class Pilot:
    """Pilot with its progress state, for a world spec and a handle mapping (whose
    `robot` it drives)."""

    def __init__(self, spec, config: PilotConfig | None = None,
                 mapping: HandleMapping | None = None) -> None:
        self.config = config or PilotConfig()
        self.mapping = mapping or HandleMapping()
        self.path = path_of(spec)
        self.state = PilotState()

    def reset(self) -> None:
        self.state = PilotState()

    def wanted_velocity(self, robot_pose, scan: LaserScan | None = None,
                        scan_pose=None) -> tuple[float, float]:
        """(v [m/s], omega [rad/s]) the pilot wants now; advances its progress."""
        cmd, self.state = pilot_step(self.config, self.path, self.state, robot_pose,
                                     scan, scan_pose, robot=self.mapping.robot)
        return cmd

    def wanted_handle(self, robot_pose, scan: LaserScan | None = None,
                      scan_pose=None) -> tuple[float, float]:
        """The handle position (x forward, y left) [m] that asks for the wanted velocity."""
        return self.mapping.handle_for(*self.wanted_velocity(robot_pose, scan, scan_pose))
