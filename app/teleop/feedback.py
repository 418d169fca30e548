"""Force feedback rendered from the lidar: a handle-frame force [N] that pushes back.

The latest scan's returns are stored as points in the world frame (using the
robot pose when the scan was taken); at every world step (100 Hz) they are
re-expressed in the robot's current frame, so a 5 Hz scan gives a force that
follows the robot as it moves (no 200 ms steps); the session engine ramps it
linearly over the next world period, so the handle feels no 10 ms steps either.

For each return i, in the robot frame: p_i its position, rho_i = |p_i| - R
the clearance from the robot's disc (radius R, the run's `RobotConfig.radius_m`),
u_i = p_i / |p_i|.

Spring field (obstacle proximity, all directions):

    w_i     = clip((d0 - rho_i) / d0, 0, 1)           d0: influence distance
    F_s     = -k_beam * sum_i w_i u_i, magnitude saturated at F_s,max

Time-to-collision term (closing in the direction of travel; forward speed v):

    c_i     = v * u_i,x                               closing speed of return i
    tau_i   = max(rho_i, 0) / c_i                     for c_i > 0 and rho_i < d0
    urgency = clip((tau_max - min_i tau_i) / (tau_max - tau_hard), 0, 1)
    F_t     = -sign(v) * F_t,max * urgency * x_hat    pushes the handle toward zero speed

F = F_s + F_t, magnitude limited to F_max (default 10 N). Handle frame =
robot frame: fx forward, fy left, so an obstacle ahead gives fx < 0 and one on
the left gives fy < 0 (turn right, away from it). Both terms vanish with no
return within d0; the spring term does not depend on speed, the TTC term is
zero when stopped. Returns reported too close (-inf, below range_min) count as
obstacles at range_min on their beam (REP 117: "too close to measure").

Continuity: every term is a continuous function of the robot pose and speed
for a held scan (the sum has no normalization by the number of active beams,
which would jump as beams enter). Points farther than R + d0 + `keep_margin_m`
from the robot's centre at the scan pose are dropped when a scan arrives; with the default 1 m
margin, that matters only after 4.5 s without a new scan at the Burger's top speed
(0.22 m/s). The TTC gate rho_i < d0 can switch a term on at a non-zero value only if
v * tau_max > d0 (the defaults need v > 0.33 m/s, above the Burger's top speed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.core.jit import kernel
from app.errors import InputError
from sim.lidar import LaserScan
from sim.robot import RobotConfig


@dataclass(frozen=True)
class FeedbackConfig:
    """Force-rendering parameters. Distances [m], times [s], forces [N]."""

    enabled: bool = True
    influence_distance_m: float = 0.5     # d0
    spring_gain_n: float = 0.15           # k_beam: force per fully weighted return
    spring_max_n: float = 6.0             # F_s,max
    ttc_max_n: float = 6.0                # F_t,max
    ttc_hard_s: float = 0.5               # tau_hard: full TTC force at or below this
    ttc_max_s: float = 1.5                # tau_max: no TTC force above this
    max_force_n: float = 10.0             # F_max, the limit of the total
    keep_margin_m: float = 1.0

    def __post_init__(self) -> None:
        for name in ("influence_distance_m", "spring_max_n", "max_force_n", "ttc_max_s"):
            if not getattr(self, name) > 0:
                raise InputError(f"feedback.{name}: must be > 0, got {getattr(self, name)!r}")
        for name in ("spring_gain_n", "ttc_max_n", "ttc_hard_s", "keep_margin_m"):
            if not getattr(self, name) >= 0:
                raise InputError(f"feedback.{name}: must be >= 0, got {getattr(self, name)!r}")
        if not self.ttc_hard_s < self.ttc_max_s:
            raise InputError(f"feedback.ttc_hard_s: must be < ttc_max_s ({self.ttc_max_s:g}), "
                             f"got {self.ttc_hard_s:g}")


_ZERO = np.zeros(2)


class FeedbackRenderer:
    """Holds the latest scan as world points; `force()` is cheap enough for 1 kHz.
    robot: the robot the run drives (its disc radius R); default the Burger's."""

    def __init__(self, config: FeedbackConfig | None = None,
                 robot: RobotConfig | None = None) -> None:
        self.config = config or FeedbackConfig()
        self.robot_radius_m = (robot or RobotConfig()).radius_m
        self.enabled = self.config.enabled
        self._points = np.zeros(0, complex)   # returns near the scan pose, world x + iy [m]

    def reset(self) -> None:
        self._points = np.zeros(0, complex)

    def update_scan(self, scan: LaserScan, scan_pose) -> None:
        """Take a new scan, taken with the robot at `scan_pose` (x, y, yaw) world frame."""
        cfg = self.config
        r = np.asarray(scan.ranges, dtype=float)
        r = np.where(r == -np.inf, scan.range_min, r)
        ok = np.isfinite(r)
        ox, oy, oyaw = scan.sensor_offset
        x, y, yaw = scan_pose
        c, s = math.cos(yaw), math.sin(yaw)
        sx, sy = x + c * ox - s * oy, y + s * ox + c * oy       # sensor position, world
        a = scan.angles[ok] + (yaw + oyaw)
        rr = r[ok]
        pts = (sx + rr * np.cos(a)) + 1j * (sy + rr * np.sin(a))
        keep = self.robot_radius_m + cfg.influence_distance_m + cfg.keep_margin_m
        self._points = np.ascontiguousarray(pts[np.abs(pts - complex(x, y)) <= keep])

    def force(self, robot_pose, robot_velocity) -> np.ndarray:
        """Handle-frame force (fx forward, fy left) [N] at the robot's current pose
        (x, y, yaw) world frame and velocity (v [m/s], omega [rad/s])."""
        pts = self._points
        if not self.enabled or not len(pts):
            return _ZERO.copy()
        cfg = self.config
        x, y, yaw = robot_pose
        out = np.empty(2)
        _force(pts, float(x), float(y), float(yaw), self.robot_radius_m,
               cfg.influence_distance_m, cfg.spring_gain_n, cfg.spring_max_n,
               float(robot_velocity[0]), cfg.ttc_max_n, cfg.ttc_max_s, cfg.ttc_hard_s,
               cfg.max_force_n, out)
        return out


@kernel
def _force(pts: np.ndarray, x: float, y: float, yaw: float, r0: float, d0: float,
           k: float, spring_max: float, v: float, ttc_max_n: float, ttc_max_s: float,
           ttc_hard_s: float, max_force: float, out: np.ndarray) -> None:
    """The feedback force into out (fx, fy) [N]: the spring term -k sum w_i u_i over the
    returns within r0 + d0 (w_i = min((r0 + d0 - |z_i|) / d0, 1)), capped at spring_max;
    the time-to-collision term from the nearest collision 1 / tau_i = v u_x,i / rho_i at
    speed v; the total capped at max_force. Points are complex world x + iy [m]; one
    subtraction and one rotation take them to the robot frame (compiled: 1 kHz-cheap)."""
    turn = complex(math.cos(yaw), -math.sin(yaw))
    centre = complex(x, y)
    total = 0j
    inv_tau = -math.inf
    found = False
    for i in range(pts.shape[0]):
        z = (pts[i] - centre) * turn
        dist = abs(z)
        if not dist < r0 + d0:
            continue
        found = True
        w = min((r0 + d0 - dist) * (1.0 / d0), 1.0)
        total += (w / dist) * z
        rho = max(dist - r0, 1e-12)
        inv_tau = max(inv_tau, (v * z.real) / (dist * rho))
    out[0], out[1] = 0.0, 0.0
    if not found:
        return
    f = -k * total
    mag = abs(f)
    if mag > spring_max:
        f *= spring_max / mag
    fx, fy = f.real, f.imag
    if v != 0.0 and ttc_max_n > 0 and inv_tau > 0.0:
        urgency = (ttc_max_s - 1.0 / inv_tau) / (ttc_max_s - ttc_hard_s)
        if urgency > 0.0:
            fx -= math.copysign(ttc_max_n * min(urgency, 1.0), v)
    mag = math.hypot(fx, fy)
    if mag > max_force:
        fx, fy = fx * max_force / mag, fy * max_force / mag
    out[0], out[1] = fx, fy
