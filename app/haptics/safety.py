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

from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from app.core import safety as kernels


class SafetyState(StrEnum):
    """The device's safety state; the values are what samples, snapshots and files show."""

    RUNNING = "running"    # the controller drives the legs, within the limits
    HOLDING = "holding"    # tripped: the legs are held with a damped law
    OFF = "off"            # forces off, until the loop's reset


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
    state: SafetyState   # the state it led to


class SafetySupervisor:
    """The loop's safety state and its limits (kernels in `app.core.safety`).

    ss: the packed state the tick's kernels update in place; events: what happened,
    with the reasons in words.
    """

    def __init__(self, config: SafetyConfig = SafetyConfig()) -> None:
        self.config = config
        self.events: list[SafetyEvent] = []
        self.ss = np.zeros(kernels.N_SS)
        self.prm = np.array([config.max_leg_force, config.max_linear_speed,
                             config.max_angular_speed, config.hold_time, config.hold_damping,
                             config.hold_average_time], dtype=float)

    @property
    def state(self) -> SafetyState:
        return _STATES[int(self.ss[kernels.SS_CODE])]

    def reset(self) -> None:
        self.ss[:] = 0.0
        self.events.clear()

    @property
    def running(self) -> bool:
        return self.ss[kernels.SS_CODE] == kernels.RUNNING

    @property
    def last_reason(self) -> str | None:
        return self.events[-1].reason if self.events else None

    def trip(self, t: float, reason: str) -> None:
        """Go to the safe state (once; later trips while safe are not recorded)."""
        if kernels.trip(self.ss, t):
            self.events.append(SafetyEvent(t, reason, SafetyState.HOLDING))

    def tripped(self, t: float, reason: str) -> None:
        """Record the reason of a trip the tick's kernels made at time t."""
        self.events.append(SafetyEvent(t, reason, SafetyState.HOLDING))

    def hold_ended(self, t: float) -> None:
        """Record that the hold time ended at t and forces went off."""
        self.events.append(SafetyEvent(t, "hold time over: forces off", SafetyState.OFF))


_STATES = {kernels.RUNNING: SafetyState.RUNNING, kernels.HOLDING: SafetyState.HOLDING,
           kernels.OFF: SafetyState.OFF}
SAFETY_CODES = {state: code for code, state in _STATES.items()}  # the kernel's code of a state


def motion_message(code: int, value: float, config: SafetyConfig) -> str | None:
    """The words for a `app.core.safety.check_motion` result (None when it is fine)."""
    if code == kernels.MOTION_NOT_FINITE:
        return "non-finite platform velocity estimate (NaN)"
    if code == kernels.MOTION_LINEAR:
        return (f"platform speed {value:.3f} m/s above the limit "
                f"{config.max_linear_speed} m/s")
    if code == kernels.MOTION_ANGULAR:
        return (f"platform angular rate {value:.2f} rad/s above the limit "
                f"{config.max_angular_speed} rad/s")
    return None
