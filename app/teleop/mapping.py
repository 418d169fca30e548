"""Handle position -> robot command (rate control, thesis Figure 23), and its inverse.

Handle frame: x forward, y left [m] from the handle's home. Per axis:

    u = clip(p / travel, -1, 1)                      normalized travel
    s = sign(u) max(0, (|u| - d) / (1 - d))          dead zone d, rescaled to reach 1
    s = sign(s) |s|^expo                             expo >= 1: finer near centre
    v = v_max s_x,   omega = omega_max s_y           + omega counter-clockwise (left)

then (v, omega) are scaled together by kappa so the faster wheel stays within
the wheel-speed limit (`sim.robot.limit_command`): full v and full omega
cannot be had together. Default travel +-10 mm: about 8 N of hand force at
the thesis's admittance stiffness K = 800 N/m, inside the actuators' rated 17 N.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from app.errors import InputError
from sim.robot import RobotConfig, limit_command


@dataclass(frozen=True)
class HandleMapping:
    """travel_x_m, travel_y_m: handle travel for full scale [m]; dead_zone: fraction
    of the travel; expo: exponent >= 1; robot: the speed and wheel limits."""

    travel_x_m: float = 0.010
    travel_y_m: float = 0.010
    dead_zone: float = 0.10
    expo: float = 1.0
    robot: RobotConfig = field(default_factory=RobotConfig)

    def __post_init__(self) -> None:
        if not (self.travel_x_m > 0 and self.travel_y_m > 0):
            raise InputError(f"mapping.travel: must be > 0, got "
                             f"({self.travel_x_m:g}, {self.travel_y_m:g})")
        if not 0 <= self.dead_zone < 1:
            raise InputError(f"mapping.dead_zone: must be in [0, 1), got {self.dead_zone:g}")
        if not self.expo >= 1:
            raise InputError(f"mapping.expo: must be >= 1, got {self.expo:g}")

    def _shape(self, p: float, travel: float) -> float:
        u = min(max(p / travel, -1.0), 1.0)
        s = max(0.0, (abs(u) - self.dead_zone) / (1.0 - self.dead_zone))
        return math.copysign(s ** self.expo, u) if s > 0 else 0.0

    def _unshape(self, s: float, travel: float) -> float:
        s = min(max(s, -1.0), 1.0)
        if s == 0.0:
            return 0.0
        mag = abs(s) ** (1.0 / self.expo)
        return math.copysign(self.dead_zone + (1.0 - self.dead_zone) * mag, s) * travel

    def command(self, handle_x_m: float, handle_y_m: float) -> tuple[float, float]:
        """(v [m/s], omega [rad/s]) for a handle position (x forward, y left) [m]."""
        r = self.robot
        v = r.v_max * self._shape(handle_x_m, self.travel_x_m)
        omega = r.omega_max * self._shape(handle_y_m, self.travel_y_m)
        return limit_command(v, omega, r)

    def handle_for(self, v: float, omega: float) -> tuple[float, float]:
        """The handle position (x, y) [m] whose command is (v, omega) made feasible.

        (v, omega) is first limited like a command (speed clip, kappa scaling),
        so `command(*handle_for(v, w)) == limit_command(v, w)`. Zero maps to the
        centre; any non-zero value to just outside the dead zone or beyond.
        """
        r = self.robot
        v, omega = limit_command(v, omega, r)
        return (self._unshape(v / r.v_max, self.travel_x_m),
                self._unshape(omega / r.omega_max, self.travel_y_m))
