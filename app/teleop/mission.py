"""The teleoperation mission: reach the goal circle; metrics of how it went.

Success: the robot's centre inside the goal circle. From then on the metrics
are frozen (completion ends the mission). Time-weighted: the mean feedback
force and the time within the influence distance add `dt` per update, so the
caller may update at any rate (world rate or haptic rate).
"""

from __future__ import annotations

import math

import numpy as np


class Mission:
    """goal_position [m] world frame, goal_radius [m]; influence_distance_m [m]:
    the clearance below which time counts as "within influence"."""

    def __init__(self, goal_position, goal_radius: float,
                 influence_distance_m: float = 0.5) -> None:
        self.goal = (float(goal_position[0]), float(goal_position[1]))
        self.goal_radius = float(goal_radius)
        self.influence = float(influence_distance_m)
        self.reset()

    @classmethod
    def for_world(cls, spec, influence_distance_m: float = 0.5) -> Mission:
        """The mission of a `sim.world.WorldSpec`."""
        return cls(spec.goal_position, spec.goal_radius, influence_distance_m)

    def reset(self) -> None:
        self.completed = False
        self.completion_time_s: float | None = None
        self.collisions = 0
        self.min_clearance_m = math.inf
        self.path_length_m = 0.0
        self.time_in_influence_s = 0.0
        self._force_integral = 0.0
        self._time = 0.0
        self.max_feedback_force_n = 0.0
        self._last_xy: tuple[float, float] | None = None

    def update(self, t: float, dt: float, robot_pose, clearance: float,
               feedback_force_n, collisions: int) -> None:
        """One sample at sim time t [s] covering the last dt [s]: robot pose (x, y, yaw)
        world frame, clearance [m], feedback force (vector [N] or magnitude), collision
        count so far."""
        if self.completed:
            return
        x, y = float(robot_pose[0]), float(robot_pose[1])
        if self._last_xy is not None:
            self.path_length_m += math.hypot(x - self._last_xy[0], y - self._last_xy[1])
        self._last_xy = (x, y)
        self.collisions = int(collisions)
        self.min_clearance_m = min(self.min_clearance_m, float(clearance))
        if clearance < self.influence:
            self.time_in_influence_s += dt
        force = float(np.linalg.norm(feedback_force_n))
        self._force_integral += force * dt
        self._time += dt
        self.max_feedback_force_n = max(self.max_feedback_force_n, force)
        if math.hypot(x - self.goal[0], y - self.goal[1]) < self.goal_radius:
            self.completed = True
            self.completion_time_s = float(t)

    def metrics(self) -> dict:
        """JSON-ready metrics (None where not yet defined)."""
        return {
            "completed": self.completed,
            "completion_time_s": self.completion_time_s,
            "collisions": self.collisions,
            "min_clearance_m": None if math.isinf(self.min_clearance_m) else self.min_clearance_m,
            "path_length_m": self.path_length_m,
            "time_in_influence_s": self.time_in_influence_s,
            "mean_feedback_force_n": self._force_integral / self._time if self._time else 0.0,
            "max_feedback_force_n": self.max_feedback_force_n,
        }
