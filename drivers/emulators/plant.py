"""What the emulators emulate: the `Plant` protocol, a servo stand-in, locking and a clock.

The bus emulator turns register writes into `set_goal` / `set_force_enabled`
calls in physical units (pin-to-pin leg length [m], speed limit [m/s], force
limit [N]) and answers reads from `lengths_m`, `velocities_mps` and
`leg_forces_n`; the sensor emulator streams `wrench_sensor`. Two plants
implement it: `ServoPlant` here (first-order, rate- and force-limited, no
mechanics: fast and exact for protocol tests) and
`drivers.emulators.mujoco_plant.MujocoPlant` (the MuJoCo Stewart device).
A plant with a handle and a platform, as MuJoCo's, is also a `HandlePlant`: a
simulated hand can push the handle and its true pose can be read, the two side
channels that have no wire on the real device; `handle_plant` says which.

Both emulators and the real-time `PlantClock` run in their own threads, so
they share one plant through `LockedPlant`. Without a clock the plant stands
still unless a test calls `step` itself, which keeps protocol tests exact.
"""

from __future__ import annotations

import threading
import time
from typing import Protocol, runtime_checkable

import numpy as np

from drivers import mightyzap_model as mz

# The emulators' default pin-to-pin leg range when no device description gives one [m]
# (about the thesis device's, app/data/thesis_device.toml).
THESIS_MIN_LENGTH_M = 0.2243
THESIS_MAX_LENGTH_M = 0.3153


class Plant(Protocol):
    """A set of servo legs and an F/T sensor, in SI units; legs indexed 0..n_legs-1."""

    n_legs: int

    def set_goal(self, leg: int, length_m: float, speed_mps: float, force_limit_n: float) -> None:
        """Servo `leg` to `length_m`, at most at `speed_mps` and pushing `force_limit_n`."""

    def set_force_enabled(self, leg: int, on: bool) -> None:
        """Motor power of `leg`; off = no force, the rod back-drivable."""

    def step(self, dt_s: float) -> None:
        """Advance by `dt_s` seconds."""

    def lengths_m(self) -> np.ndarray:
        """Pin-to-pin leg lengths (n_legs,) [m]."""

    def velocities_mps(self) -> np.ndarray:
        """Leg extension rates (n_legs,) [m/s]."""

    def leg_forces_n(self) -> np.ndarray:
        """Force each motor exerts (n_legs,) [N], + extending."""

    def wrench_sensor(self) -> np.ndarray:
        """Handle-on-sensor wrench (6,) [N, N m] in the sensor frame."""


@runtime_checkable
class HandlePlant(Plant, Protocol):
    """A plant with a handle a simulated hand pushes and a platform whose pose is known."""

    def apply_handle_wrench(self, wrench_world: np.ndarray) -> None:
        """The simulated hand's wrench on the handle (6,) [N, N m], base frame."""

    def pose(self) -> np.ndarray:
        """The platform's true pose (6,) [m, rad] (ground truth)."""


class NoHandleError(RuntimeError):
    """A side channel of a `HandlePlant` was asked of a plant without a handle."""


def handle_plant(plant: Plant, what: str) -> HandlePlant:
    """`plant` as a `HandlePlant`, or a `NoHandleError` saying that `what` needs one."""
    if isinstance(plant, HandlePlant):
        return plant
    raise NoHandleError(f"{what} needs a plant with a handle (MujocoPlant); "
                        f"{type(plant).__name__} has none")


class ServoPlant:
    """First-order servo legs: the rod approaches its goal with time constant `tau_s`,
    at most at the speed limit; the reported force is a stiff spring on the error,
    clipped to the force limit. The wrench is whatever `wrench` is set to."""

    def __init__(self, n_legs: int = 6, min_length_m: float = THESIS_MIN_LENGTH_M,
                 max_length_m: float = THESIS_MAX_LENGTH_M, tau_s: float = 0.02,
                 stiffness_n_per_m: float = 20000.0) -> None:
        self.n_legs = n_legs
        self.min_length_m, self.max_length_m = min_length_m, max_length_m
        self.tau_s = tau_s
        self.stiffness = stiffness_n_per_m
        mid = (min_length_m + max_length_m) / 2
        self._x = np.full(n_legs, mid)
        self._v = np.zeros(n_legs)
        self._goal = np.full(n_legs, mid)
        self._speed = np.full(n_legs, mz.NO_LOAD_SPEED_MPS)      # power-up Goal Speed
        self._force_limit = np.full(n_legs, mz.stall_force_n(mz.DEFAULT_CURRENT_MA))
        self._on = np.ones(n_legs, dtype=bool)
        self.wrench = np.zeros(6)

    def set_goal(self, leg: int, length_m: float, speed_mps: float, force_limit_n: float) -> None:
        self._goal[leg] = min(max(length_m, self.min_length_m), self.max_length_m)
        self._speed[leg] = max(speed_mps, 0.0)
        self._force_limit[leg] = max(force_limit_n, 0.0)

    def set_force_enabled(self, leg: int, on: bool) -> None:
        self._on[leg] = on

    def step(self, dt_s: float) -> None:
        v = (self._goal - self._x) / self.tau_s
        v = np.clip(v, -self._speed, self._speed)
        v[~self._on] = 0.0
        # Never overshoot the goal within one step.
        self._x = np.where(self._on, self._x + np.clip(v * dt_s, -np.abs(self._goal - self._x),
                                                       np.abs(self._goal - self._x)), self._x)
        self._v = v

    def lengths_m(self) -> np.ndarray:
        return self._x.copy()

    def velocities_mps(self) -> np.ndarray:
        return self._v.copy()

    def leg_forces_n(self) -> np.ndarray:
        f = np.clip(self.stiffness * (self._goal - self._x), -self._force_limit, self._force_limit)
        return np.where(self._on, f, 0.0)

    def wrench_sensor(self) -> np.ndarray:
        return np.array(self.wrench, dtype=float)


class LockedPlant:
    """A plant shared by threads: every call holds one lock."""

    def __init__(self, plant: Plant) -> None:
        self.inner = plant
        self.n_legs = plant.n_legs
        self.lock = threading.RLock()

    def set_goal(self, leg: int, length_m: float, speed_mps: float, force_limit_n: float) -> None:
        with self.lock:
            self.inner.set_goal(leg, length_m, speed_mps, force_limit_n)

    def set_force_enabled(self, leg: int, on: bool) -> None:
        with self.lock:
            self.inner.set_force_enabled(leg, on)

    def step(self, dt_s: float) -> None:
        with self.lock:
            self.inner.step(dt_s)

    def lengths_m(self) -> np.ndarray:
        with self.lock:
            return self.inner.lengths_m()

    def velocities_mps(self) -> np.ndarray:
        with self.lock:
            return self.inner.velocities_mps()

    def leg_forces_n(self) -> np.ndarray:
        with self.lock:
            return self.inner.leg_forces_n()

    def wrench_sensor(self) -> np.ndarray:
        with self.lock:
            return self.inner.wrench_sensor()


class PlantClock:
    """Steps a plant in real time in a background thread, `period_s` at a time,
    sleeping at least `min_gap_s` between steps.

    A plant that raises stops the clock; the exception is kept in `error`
    (the emulators keep answering from the frozen state).
    """

    def __init__(self, plant: Plant, period_s: float = 0.002, min_gap_s: float = 0.0002) -> None:
        self.plant = plant
        self.period_s = period_s
        self.min_gap_s = min_gap_s  # least sleep between two steps [s]
        self.error: BaseException | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name="plant-clock", daemon=True)

    def start(self) -> PlantClock:
        self._thread.start()
        return self

    def stop(self) -> None:
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(timeout=2.0)

    def _run(self) -> None:
        next_t = time.monotonic()
        while not self._stop.is_set():
            next_t += self.period_s
            try:
                self.plant.step(self.period_s)
            except Exception as exc:  # noqa: BLE001 - any plant failure stops the clock
                self.error = exc
                return
            delay = next_t - time.monotonic()
            if delay < -0.1:
                next_t = time.monotonic()  # fell behind: drop the backlog, stay real time
            # Never step back to back: a clock catching up would re-take the plant lock
            # before a woken emulator could, and a reply or sensor frame waiting on the
            # lock would starve until the clock caught up (up to the 100 ms above).
            self._stop.wait(max(delay, self.min_gap_s))
