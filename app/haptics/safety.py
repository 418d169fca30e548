"""Safety in the haptic loop: limits, trips and the safe state.

Running, the supervisor clips leg forces to the limit (reporting which legs)
and watches the platform velocity. A trip (FK failure, a NaN, the pose leaving
the workspace, overspeed, a device error) moves it to `holding`: the legs are
held with a damped law, tau_i = tau_hold,i - c dl_i/dt, where tau_hold is a
slow average of the last good commands (it carries the weight the controller
had learned), for `hold_time`; then `off`: forces off. Leaving `off` takes an
explicit `reset()` (the loop's reset: device at rest, tared). The supervisor
never raises: the reason goes into `events`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

RUNNING, HOLDING, OFF = "running", "holding", "off"


@dataclass(frozen=True)
class SafetyConfig:
    max_leg_force: float = 34.0              # [N] (MightyZap 12Lf-17F-90 max applicable load)
    max_linear_speed: float = 0.5            # platform [m/s]
    max_angular_speed: float = 6.0           # platform Euler rates [rad/s]
    hold_time: float = 0.5                   # damped hold before forces off [s]
    hold_damping: float = 40.0               # leg damping while holding [N s/m]
    hold_average_time: float = 0.2           # time constant of the hold-force average [s]


@dataclass(frozen=True)
class SafetyEvent:
    time: float       # [s]
    reason: str
    state: str        # the state it led to


@dataclass
class SafetySupervisor:
    config: SafetyConfig = SafetyConfig()
    state: str = RUNNING
    events: list[SafetyEvent] = field(default_factory=list)

    def __post_init__(self) -> None:
        self._tau_hold = np.zeros(6)
        self._t_trip = 0.0

    def reset(self) -> None:
        self.state = RUNNING
        self.events.clear()
        self._tau_hold = np.zeros(6)

    @property
    def running(self) -> bool:
        return self.state == RUNNING

    @property
    def last_reason(self) -> str | None:
        return self.events[-1].reason if self.events else None

    def trip(self, t: float, reason: str) -> None:
        """Go to the safe state (once; later trips while safe are recorded only if new)."""
        if self.state == RUNNING:
            self.state = HOLDING
            self._t_trip = t
            self.events.append(SafetyEvent(t, reason, HOLDING))

    def check_motion(self, velocity) -> str | None:
        """A reason when the platform moves faster than allowed or a value is not finite."""
        if not all(math.isfinite(v) for v in velocity):
            return "non-finite platform velocity estimate (NaN)"
        lin = math.sqrt(sum(v * v for v in velocity[:3]))
        if lin > self.config.max_linear_speed:
            return (f"platform speed {lin:.3f} m/s above the limit "
                    f"{self.config.max_linear_speed} m/s")
        ang = max(abs(v) for v in velocity[3:])
        if ang > self.config.max_angular_speed:
            return (f"platform angular rate {ang:.2f} rad/s above the limit "
                    f"{self.config.max_angular_speed} rad/s")
        return None

    def limit(self, dt: float, tau: np.ndarray) -> tuple[np.ndarray, tuple[bool, ...]]:
        """Clip running leg forces to the limit and learn the hold forces from them."""
        lim = self.config.max_leg_force
        saturated = tuple(abs(x) > lim for x in tau.tolist())
        if any(saturated):
            tau = np.clip(tau, -lim, lim)
        a = min(1.0, dt / self.config.hold_average_time)
        self._tau_hold += a * (tau - self._tau_hold)
        return tau, saturated

    def safe_forces(self, t: float, leg_velocity: np.ndarray) -> np.ndarray:
        """Leg forces of the safe state at time t: damped hold, then zero (state `off`)."""
        if self.state == HOLDING and t - self._t_trip >= self.config.hold_time:
            self.state = OFF
            self.events.append(SafetyEvent(t, "hold time over: forces off", OFF))
        if self.state == OFF:
            return np.zeros(6)
        v = np.nan_to_num(np.asarray(leg_velocity, float))
        tau = self._tau_hold - self.config.hold_damping * v
        lim = self.config.max_leg_force
        return np.clip(np.nan_to_num(tau), -lim, lim)
