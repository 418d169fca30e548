"""Virtual force-sensor input: operator models that push the simulated handle.

For users without a sensor (or without hands free): each model is an
`Operator` (the haptic loop and the session engine ask nothing else of one)
and returns the wrench a simulated hand applies to the handle [fx, fy, fz, tx, ty, tz] in the
base frame at the handle's COM, or None when the hand is off. The device
applies it physically (`HapticDevice.apply_handle_wrench`), so the simulated
F/T sensor measures it, as it would a real hand.

- `VirtualHand`: a spring-damper from an intended handle offset (from home) to
  the handle; it yields when the device pushes back.
- `ForceProfile`: a wrench time series (CSV or generated signals).
- `LiveHand`: a virtual hand whose target the UI sets at about 20 Hz; the
  target is ramped between updates inside the 1 kHz loop so the force has no
  steps; `release()` lets go.
"""

from __future__ import annotations

import functools
import math
import threading
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from app.haptics.signals import Channels
from sim.world_sim import WorldSim


class Operator(Protocol):
    """Whoever pushes the simulated handle: what the haptic loop and the session engine ask.

    Offsets are from home (6,) [m, rad]; wrenches [fx, fy, fz, tx, ty, tz] in the base
    frame at the handle's COM [N, N m]. Operators without a script or without a view of
    the world implement `reset` and `update` as no-ops.
    """

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        """The hand's wrench at loop time `t` [s] for the measured handle offset and its rate
        [m/s, rad/s]; None: the hand is off the handle."""

    def hand_target(self, t: float) -> np.ndarray | None:
        """The offset (6,) the hand pulls the handle towards at `t` [s]; None when it has none
        (it lets go, or pushes with a wrench whatever the handle does)."""

    def reset(self) -> None:
        """Back to the start of its script (a session's reset)."""

    def update(self, world: WorldSim) -> None:
        """Look at the robot's world, at the world rate (a pilot chooses its target)."""


@dataclass(frozen=True)
class HandConfig:
    """stiffness [N/m, N m/rad] and damping [N s/m, N m s/rad] per axis of the offset;
    max_force: the largest push the hand makes [N] (the norm of its force; a person
    pushing against force feedback tires, a spring would not)."""

    stiffness: tuple[float, ...] = (1000.0, 1000.0, 1000.0, 0.0, 0.0, 0.0)
    damping: tuple[float, ...] = (10.0, 10.0, 10.0, 0.0, 0.0, 0.0)
    max_force: float = math.inf

    def __post_init__(self) -> None:
        if len(self.stiffness) != 6 or len(self.damping) != 6:
            raise ValueError("hand stiffness and damping need 6 values each")
        if min(self.stiffness) < 0 or min(self.damping) < 0:
            raise ValueError("hand stiffness and damping must be >= 0")
        if not self.max_force > 0:
            raise ValueError(f"hand max_force must be > 0, got {self.max_force}")

    @functools.cached_property
    def gains(self) -> tuple[np.ndarray, np.ndarray]:
        """(stiffness, damping) as arrays (6,), made once: the hand pushes at 1 kHz."""
        return np.array(self.stiffness, dtype=float), np.array(self.damping, dtype=float)

    def equilibrium_fraction(self, admittance_stiffness: float, axis: int = 0) -> float:
        """Where a held target puts the handle against the admittance: K_h / (K_h + K)."""
        k = self.stiffness[axis]
        return k / (k + admittance_stiffness)


def spring_damper(config: HandConfig, target_offset: np.ndarray, handle_offset: np.ndarray,
                  handle_velocity: np.ndarray) -> np.ndarray:
    """The hand's wrench (6,): a spring-damper from the handle to `target_offset`, its
    force's norm capped at `config.max_force`."""
    k, d = config.gains
    w = k * (np.asarray(target_offset) - handle_offset) - d * handle_velocity
    norm = math.sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2])
    if norm > config.max_force:
        w[:3] *= config.max_force / norm
    return w


@dataclass(frozen=True)
class VirtualHand:
    """A hand holding the handle towards `target(t)`, an offset from home (6,) [m, rad]."""

    target: Channels
    config: HandConfig = HandConfig()

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        return spring_damper(self.config, self.target.value(t), handle_offset, handle_velocity)

    def hand_target(self, t: float) -> np.ndarray | None:
        return self.target.value(t)

    def reset(self) -> None:
        pass   # a function of time: nothing to rewind

    def update(self, world: WorldSim) -> None:
        pass


@dataclass(frozen=True)
class ForceProfile:
    """A hand that pushes with `wrench(t)` whatever the handle does."""

    wrench: Channels

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        return self.wrench.value(t)

    def hand_target(self, t: float) -> np.ndarray | None:
        return None   # it pushes, it does not hold a place

    def reset(self) -> None:
        pass   # a function of time: nothing to rewind

    def update(self, world: WorldSim) -> None:
        pass


class LiveHand:
    """The UI's hand: `set_target` at ~20 Hz from another thread, ramped over `ramp` [s]."""

    def __init__(self, config: HandConfig = HandConfig(), ramp: float = 0.05) -> None:
        self.config = config
        self.ramp = ramp
        self._lock = threading.Lock()
        self._from = np.zeros(6)
        self._to: np.ndarray | None = None
        self._t_set = 0.0
        self._now = 0.0

    def set_target(self, offset: np.ndarray) -> None:
        """Grab (or move) the handle towards `offset` (6,) from home [m, rad]."""
        with self._lock:
            self._from = (self._current(self._now, self._to) if self._to is not None
                          else np.asarray(offset, float))
            self._to = np.asarray(offset, float)
            self._t_set = self._now

    def release(self) -> None:
        with self._lock:
            self._to = None

    def _current(self, t: float, to: np.ndarray) -> np.ndarray:
        """The target ramped from `_from` towards `to` at `t` [s]."""
        a = min(1.0, (t - self._t_set) / self.ramp) if self.ramp > 0 else 1.0
        return self._from + a * (to - self._from)

    def target(self, t: float) -> np.ndarray | None:
        with self._lock:
            self._now = t
            return None if self._to is None else self._current(t, self._to)

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        target = self.target(t)
        if target is None:
            return None
        return spring_damper(self.config, target, handle_offset, handle_velocity)

    def hand_target(self, t: float) -> np.ndarray | None:
        return self.target(t)

    def reset(self) -> None:
        self.release()

    def update(self, world: WorldSim) -> None:
        pass   # the UI moves it
