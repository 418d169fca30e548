"""A TurtleBot3-Burger-like differential-drive robot as a dynamic pymunk body.

The robot is a disc (radius 0.105 m, centred on the wheel axle, the
`base_footprint` origin). Before each physics step its body velocity is set to
the unicycle velocity of the current (v, omega) (heading taken mid-step), then
the contact solver removes any component into an obstacle: the robot stops at
walls and slides along them (friction 0), and cannot pass through them, unlike
a kinematic body.

The (v, omega) it drives with follows the command through limits: |v| <=
v_max, |omega| <= omega_max, the wheel-speed limit (both scaled together by
kappa so the faster wheel stays within wheel_speed_max; full v and full omega
cannot be had together) and an acceleration limit per step.

Odometry reports the body's actual pose and velocity (ideal odometry: no
wheel slip, no drift). Contacts are counted one per bump: a bump starts when
the robot goes from touching nothing to touching something, and a new one can
only start after the robot has moved `rearm_clearance_m` away again (so
contact chatter while pushing or sliding is not counted twice).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import pymunk

from sim.errors import InputError
from sim.world import (
    CATEGORY_OBSTACLE,
    CATEGORY_ROBOT,
    COLLISION_TYPE_OBSTACLE,
    COLLISION_TYPE_ROBOT,
    QUERY_FILTER,
)


@dataclass(frozen=True)
class RobotConfig:
    """TurtleBot3 Burger figures (docs/world.md)."""

    radius_m: float = 0.105
    mass_kg: float = 1.0
    wheel_separation_m: float = 0.160
    v_max: float = 0.22                # [m/s]
    omega_max: float = 2.84            # [rad/s]
    # 2.84 rad/s in place needs each wheel at 2.84 * 0.08 = 0.2272 m/s.
    wheel_speed_max: float = 0.2272    # [m/s]
    accel_max: float = 1.0             # linear [m/s^2] (Gazebo max_linear_acceleration)
    angular_accel_max: float = 12.5    # [rad/s^2] = 2 * 1.0 m/s^2 / 0.160 m (wheel accel 1 m/s^2)
    rearm_clearance_m: float = 0.005   # distance to move away before a new bump counts
    clearance_horizon_m: float = 1.0   # clearance is exact up to here, reads as this beyond

    def __post_init__(self) -> None:
        for name in ("radius_m", "mass_kg", "wheel_separation_m", "v_max", "omega_max",
                     "wheel_speed_max", "accel_max", "angular_accel_max",
                     "clearance_horizon_m"):
            if not getattr(self, name) > 0:
                raise InputError(f"robot.{name}: must be > 0, got {getattr(self, name)!r}")


def limit_command(v: float, omega: float, config: RobotConfig) -> tuple[float, float]:
    """(v [m/s], omega [rad/s]) clipped to the speed limits, then kappa-scaled to the wheels."""
    v = min(max(v, -config.v_max), config.v_max)
    omega = min(max(omega, -config.omega_max), config.omega_max)
    half = omega * config.wheel_separation_m / 2.0
    fastest = max(abs(v + half), abs(v - half))
    if fastest > config.wheel_speed_max:
        kappa = config.wheel_speed_max / fastest
        v, omega = v * kappa, omega * kappa
    return v, omega


def wheel_speeds(v: float, omega: float, config: RobotConfig) -> tuple[float, float]:
    """(left, right) wheel rim speeds [m/s] for a body (v, omega)."""
    half = omega * config.wheel_separation_m / 2.0
    return v - half, v + half


def wrap_angle(a: float) -> float:
    """Angle wrapped to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class DiffDriveRobot:
    """The robot body in a world space; the only moving body, so it steps the space.

    `clearance` [m] (disc edge to the nearest obstacle surface, slightly
    negative in contact) is exact up to `clearance_horizon_m` and reads as the
    horizon beyond it. far_query_m: radius of the occasional wide query that
    bounds the clearance when the robot is far from everything, so that
    most far-away steps need no query at all.
    """

    def __init__(self, space: pymunk.Space, pose, config: RobotConfig | None = None,
                 far_query_m: float = 12.0) -> None:
        self.config = cfg = config or RobotConfig()
        self.space = space
        self._far_query = float(far_query_m)
        body = pymunk.Body(cfg.mass_kg, pymunk.moment_for_circle(cfg.mass_kg, 0, cfg.radius_m))
        body.position = (float(pose[0]), float(pose[1]))
        body.angle = float(pose[2])
        shape = pymunk.Circle(body, cfg.radius_m)
        shape.filter = pymunk.ShapeFilter(categories=CATEGORY_ROBOT, mask=CATEGORY_OBSTACLE)
        shape.collision_type = COLLISION_TYPE_ROBOT
        shape.friction = 0.0
        shape.elasticity = 0.0
        space.add(body, shape)
        space.on_collision(COLLISION_TYPE_ROBOT, COLLISION_TYPE_OBSTACLE,
                           begin=self._begin, separate=self._separate)
        self.body, self.shape = body, shape
        self.command = (0.0, 0.0)        # wanted (v, omega), as given
        self._target = (0.0, 0.0)        # the command within the limits
        self.drive = (0.0, 0.0)          # (v, omega) after limits and acceleration
        self.collisions = 0
        self._touching: set[pymunk.Shape] = set()
        self._contact_changed = False    # a contact began or ended during the last step
        self._vel_set = (0.0, 0.0)       # body velocity asked for in the last step [m/s]
        self._omega_set = 0.0
        self._armed = True
        self._bound = -math.inf          # lower bound on the clearance, from the last query
        self.clearance = self._measure_clearance(0.0)
        self.min_clearance = self.clearance

    # -- command and physics ------------------------------------------------------
    def set_command(self, v: float, omega: float) -> None:
        """Wanted linear [m/s] and angular [rad/s, + counter-clockwise] velocity."""
        if not (math.isfinite(v) and math.isfinite(omega)):
            raise InputError(f"robot command: expected finite (v, omega), got ({v}, {omega})")
        self.command = (float(v), float(omega))
        self._target = limit_command(v, omega, self.config)

    def step(self, dt: float) -> None:
        """Advance the world by dt: world step [s]."""
        cfg = self.config
        v_t, w_t = self._target
        v, omega = self.drive
        dv, dw = cfg.accel_max * dt, cfg.angular_accel_max * dt
        v = v_t if abs(v_t - v) <= dv else (v + dv if v_t > v else v - dv)
        omega = w_t if abs(w_t - omega) <= dw else (omega + dw if w_t > omega else omega - dw)
        self.drive = (v, omega)
        body = self.body
        # A frictionless disc feels no contact torque: set the turn rate directly.
        if omega != self._omega_set:
            body.angular_velocity = self._omega_set = omega
        # Reach the unicycle velocity through Chipmunk's own velocity update
        # (v += f/m dt), which runs after this step's position update and before
        # the contact solver, as a velocity_func would but without a Python
        # callback inside the step. The solver then removes any part into an
        # obstacle, and the next step moves the body with what is left, along
        # the heading in the middle of that move.
        heading = body.angle + 1.5 * omega * dt
        if self._touching or self._contact_changed:
            vx, vy = body.velocity              # the solver may have changed it
        else:
            vx, vy = self._vel_set              # no contact: exactly what was asked
        self._contact_changed = False
        tx, ty = v * math.cos(heading), v * math.sin(heading)
        k = cfg.mass_kg / dt
        body.force = (k * (tx - vx), k * (ty - vy))
        self._vel_set = (tx, ty)
        self.space.step(dt)
        self.clearance = c = self._measure_clearance(abs(v) * dt)
        if c < self.min_clearance:
            self.min_clearance = c
        if not self._armed and c > cfg.rearm_clearance_m and not self._touching:
            self._armed = True

    # -- contacts -----------------------------------------------------------------
    def _begin(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        if not self._touching and self._armed:
            self.collisions += 1
            self._armed = False
        self._touching.add(arbiter.shapes[1])
        self._contact_changed = True

    def _separate(self, arbiter: pymunk.Arbiter, space: pymunk.Space, data) -> None:
        self._touching.discard(arbiter.shapes[1])
        self._contact_changed = True

    def _measure_clearance(self, moved: float) -> float:
        """Clearance [m] after moving at most `moved` [m] since the last call.

        The nearest surface is at most `moved` farther than it was, so the query
        radius can be that small (pymunk's cost grows with the radius).
        """
        horizon = self.config.clearance_horizon_m
        r = self.config.radius_m
        self._bound -= moved + 1e-12
        if self._bound > horizon:
            return horizon
        pos = self.body.position
        radius = min(horizon, self._bound + 2.0 * (moved + 1e-9)) + r
        hit = self.space.point_query_nearest(pos, radius, QUERY_FILTER)
        if hit is None and radius < horizon + r:
            hit = self.space.point_query_nearest(pos, horizon + r, QUERY_FILTER)
        if hit is not None:
            self._bound = hit.distance - r
            return min(self._bound, horizon)
        hit = self.space.point_query_nearest(pos, self._far_query, QUERY_FILTER)
        self._bound = self._far_query - r if hit is None else hit.distance - r
        return horizon

    # -- odometry -----------------------------------------------------------------
    @property
    def touching(self) -> bool:
        return bool(self._touching)

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x [m], y [m], yaw [rad] in [-pi, pi)) world frame."""
        p = self.body.position
        return (p.x, p.y, wrap_angle(self.body.angle))

    @property
    def velocity(self) -> tuple[float, float]:
        """(v [m/s] along the heading, omega [rad/s]) as the body actually moves."""
        vel = self.body.velocity
        a = self.body.angle
        return (vel.x * math.cos(a) + vel.y * math.sin(a), self.body.angular_velocity)
