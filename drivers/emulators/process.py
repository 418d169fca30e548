"""The emulated device in its own process: plant, bus and sensor emulators, real-time clock.

In one process the emulators' threads, the plant clock, the hardware
backend's bus thread and a 1 kHz control loop all take turns on one GIL,
and a CPU-bound thread can keep an I/O thread waiting for the whole switch
interval (5 ms): replies come late and sensor frames bunch up, which the
backend's safety rightly calls faults. `EmulatorProcess` runs
`EmulatedHardware` in a spawned process instead, so the driver stack in the
caller talks to it only through the pseudo-terminals, as to real hardware.

Two side channels stand in for what has no wire on the real device:

- the simulated hand's wrench on the handle (`apply_handle_wrench`, base
  frame [N, N m]), in shared memory, applied before every plant step; on
  the real device a human hand pushes the handle;
- the platform's true pose (`true_pose`, MuJoCo ground truth), in shared
  memory after every step, and a few test queries (`peek`, `bus_commands`,
  `sensor_state`, `vanish`) over a pipe.

The child stops when asked (`stop`), when the pipe breaks (its parent died:
no orphans) and, as a daemon, when the parent exits.

    with EmulatorProcess(functools.partial(MujocoPlant, desc)) as hw:
        bus = MightyZapBus(hw.actuator_port); sensor = RftSensor(hw.sensor_port)
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing as mp
import os
import sys
import threading
import weakref
from collections.abc import Callable, Sequence
from multiprocessing.connection import Connection
from multiprocessing.process import BaseProcess
from typing import TYPE_CHECKING, Any

import numpy as np

from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS, SENSOR_BAUD
from drivers.calibration import LegCalibration
from drivers.emulators.hardware import EmulatedHardware
from drivers.emulators.plant import HandlePlant, Plant

if TYPE_CHECKING:
    from multiprocessing.sharedctypes import SynchronizedArray

# The child's threads are I/O bound but for the plant step: a short switch
# interval lets a woken emulator answer within ~0.5 ms instead of up to 5 ms.
CHILD_SWITCH_INTERVAL_S = 0.0005
# The child stands in for microcontrollers that are never descheduled: ahead of
# ordinary processes for the CPU, where allowed (as the session's engine process).
CHILD_NICE = -10


class EmulatorError(RuntimeError):
    """The emulator process failed to start, died, or did not answer."""


class EmulatorProcess:
    """`EmulatedHardware` on `plant_factory()` (picklable, called in the child)."""

    def __init__(self, plant_factory: Callable[[], Plant], ids: Sequence[int] = ACTUATOR_IDS,
                 truths: Sequence[LegCalibration] | None = None, bus_baud: int = ACTUATOR_BAUD,
                 sensor_baud: int = SENSOR_BAUD, clock_period_s: float = 0.002,
                 start_timeout_s: float = 60.0, reply_timeout_s: float = 10.0,
                 echo: bool = False, min_gap_s: float = 0.0) -> None:
        self._ctx = mp.get_context("spawn")
        self._spec = dict(plant_factory=plant_factory, ids=tuple(ids),
                          truths=None if truths is None else tuple(truths),
                          bus_baud=bus_baud, sensor_baud=sensor_baud,
                          clock_period_s=clock_period_s, echo=echo, min_gap_s=min_gap_s)
        self.start_timeout_s, self.reply_timeout_s = start_timeout_s, reply_timeout_s
        self._hand = self._ctx.Array("d", 6)                 # [N, N m], base frame
        self._pose = self._ctx.Array("d", 6)                 # [m, rad]
        self._failed = self._ctx.RawValue("i", 0)            # 1 once a child thread failed
        self._hand_view = _view(self._hand)
        self._pose_view = _view(self._pose)
        self._rpc = threading.Lock()
        self._conn: Connection | None = None
        self._process: BaseProcess | None = None
        self._finalizer: weakref.finalize | None = None
        self.actuator_port = self.sensor_port = ""

    # -- lifecycle -------------------------------------------------------------------
    def start(self) -> EmulatorProcess:
        parent, child = self._ctx.Pipe()
        self._conn = parent
        process = self._ctx.Process(
            target=serve, name="haptic-emulator", daemon=True,
            args=(child, self._spec, self._hand, self._pose, self._failed))
        self._process = process
        process.start()
        child.close()  # ours is closed: the child sees EOF if this process dies
        # Stopped also when this object is dropped unclosed (an open that failed midway).
        self._finalizer = weakref.finalize(self, _shutdown, process, parent)
        try:
            if not parent.poll(self.start_timeout_s):
                raise EmulatorError(f"emulator process did not start within "
                                    f"{self.start_timeout_s:g} s")
            status, *rest = parent.recv()
        except (EOFError, OSError) as exc:
            self.stop()
            raise EmulatorError(f"emulator process died while starting "
                                f"(exit code {process.exitcode}): {exc}") from None
        except BaseException:
            self.stop()
            raise
        if status != "ready":
            self.stop()
            raise EmulatorError(f"emulator process failed to start: {rest[0]}")
        self.actuator_port, self.sensor_port = rest
        return self

    def stop(self) -> None:
        """Ask the child to stop, then terminate/kill it if it does not; idempotent."""
        if self._finalizer is None:
            return
        with self._rpc:
            self._finalizer()
            self._conn = None

    def __enter__(self) -> EmulatorProcess:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def pid(self) -> int | None:
        return self._process.pid if self._process else None

    @property
    def alive(self) -> bool:
        return self._process is not None and self._process.is_alive()

    @property
    def error(self) -> str | None:
        """Why the emulator stopped serving (a thread failed, or the process died), or None.

        Cheap enough for every control period: a shared flag and one waitpid."""
        if self._process is None:
            return None
        if self._failed.value:
            return self._query("error") or "an emulator thread failed"
        if not self._process.is_alive():
            return f"emulator process exited (code {self._process.exitcode})"
        return None

    # -- side channels ----------------------------------------------------------------
    def apply_handle_wrench(self, wrench_world) -> None:
        """The simulated hand's wrench on the handle [N, N m], base frame (no real wire)."""
        with self._hand.get_lock():
            self._hand_view[:] = wrench_world

    def true_pose(self) -> np.ndarray:
        """The emulated platform's pose [m, rad] after the latest plant step."""
        with self._pose.get_lock():
            return self._pose_view.copy()

    # -- test queries -------------------------------------------------------------------
    def peek(self, device_id: int, register: Any) -> int:
        """An emulated actuator's register (an `ir_protocol.Register`)."""
        return self._query("peek", device_id, register.address, register.size)

    def bus_commands(self) -> int:
        """Valid packets the bus emulator received."""
        return self._query("bus_commands")

    def sensor_state(self) -> dict:
        """streaming, rate_hz, filter, bias (6,), frames_sent of the sensor emulator."""
        return self._query("sensor_state")

    def vanish(self, port: str) -> None:
        """'bus' or 'sensor': that pty closes under the driver, like an unplugged adapter."""
        self._query("vanish", port)

    def _query(self, name: str, *args: Any) -> Any:
        with self._rpc:
            if self._conn is None:
                raise EmulatorError("emulator process not running")
            try:
                self._conn.send((name, *args))
                if not self._conn.poll(self.reply_timeout_s):
                    raise EmulatorError(f"emulator process: no answer to {name!r} within "
                                        f"{self.reply_timeout_s:g} s")
                ok, value = self._conn.recv()
            except (EOFError, OSError) as exc:
                raise EmulatorError(f"emulator process gone ({exc})") from None
        if not ok:
            raise EmulatorError(f"emulator process: {name!r} failed: {value}")
        return value


def _view(shared: SynchronizedArray[Any]) -> np.ndarray:
    """A float64 numpy view of a shared ctypes array of doubles (no copy)."""
    return np.frombuffer(memoryview(shared.get_obj()), dtype=float)


def _shutdown(process: BaseProcess, conn: Connection) -> None:
    with contextlib.suppress(OSError, ValueError):  # the child is already gone
        conn.send(("stop",))
    process.join(3.0)
    if process.is_alive():
        process.terminate()
        process.join(2.0)
    if process.is_alive():
        process.kill()
        process.join(2.0)
    conn.close()


# -- the child ---------------------------------------------------------------------------
class _SharedIOPlant:
    """The plant with the hand wrench applied before, and the pose published after, each
    step, when it is a `HandlePlant` (a servo plant has neither: the shared memory stays
    zero). Otherwise the plant's own `Plant` methods."""

    def __init__(self, plant: Plant, hand: SynchronizedArray[Any],
                 pose: SynchronizedArray[Any]) -> None:
        self.inner, self.n_legs = plant, plant.n_legs
        self._handle = plant if isinstance(plant, HandlePlant) else None
        self._hand, self._pose = hand, pose
        self._hand_view = _view(hand)
        self._pose_view = _view(pose)
        self._publish()

    def step(self, dt_s: float) -> None:
        if self._handle is not None:
            with self._hand.get_lock():
                wrench = self._hand_view.copy()
            self._handle.apply_handle_wrench(wrench)
        self.inner.step(dt_s)
        self._publish()

    def _publish(self) -> None:
        if self._handle is not None:
            pose = self._handle.pose()
            with self._pose.get_lock():
                self._pose_view[:] = pose

    def set_goal(self, leg: int, length_m: float, speed_mps: float, force_limit_n: float) -> None:
        self.inner.set_goal(leg, length_m, speed_mps, force_limit_n)

    def set_force_enabled(self, leg: int, on: bool) -> None:
        self.inner.set_force_enabled(leg, on)

    def lengths_m(self) -> np.ndarray:
        return self.inner.lengths_m()

    def velocities_mps(self) -> np.ndarray:
        return self.inner.velocities_mps()

    def leg_forces_n(self) -> np.ndarray:
        return self.inner.leg_forces_n()

    def wrench_sensor(self) -> np.ndarray:
        return self.inner.wrench_sensor()


def serve(conn: Connection, spec: dict[str, Any], hand: SynchronizedArray[Any],
          pose: SynchronizedArray[Any], failed: ctypes.c_int) -> None:
    """The child's main: start the emulators, answer queries until told to stop."""
    sys.setswitchinterval(CHILD_SWITCH_INTERVAL_S)
    with contextlib.suppress(OSError):  # not allowed: run at the default priority
        os.nice(CHILD_NICE)             # before the threads start: they inherit it
    try:
        plant = _SharedIOPlant(spec["plant_factory"](), hand, pose)
        hw = EmulatedHardware(plant, spec["ids"], spec["truths"], bus_baud=spec["bus_baud"],
                              sensor_baud=spec["sensor_baud"],
                              clock_period_s=spec["clock_period_s"], echo=spec["echo"],
                              min_gap_s=spec["min_gap_s"]).start()
    except Exception as exc:  # noqa: BLE001 - reported to the parent, which raises it
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    conn.send(("ready", hw.actuator_port, hw.sensor_port))
    try:
        while True:
            if not conn.poll(0.05):
                if hw.error is not None:
                    failed.value = 1
                continue
            request = conn.recv()
            if request[0] == "stop":
                return
            conn.send(_answer(hw, request))
    except (EOFError, OSError):
        return  # the parent is gone: stop, leave no orphan
    finally:
        hw.stop()


def _answer(hw: EmulatedHardware, request: tuple[Any, ...]) -> tuple[bool, Any]:
    name, *args = request
    try:
        if name == "peek":
            device_id, address, size = args
            memory = hw.bus.actuator(device_id).memory  # as last written/refreshed
            return True, int.from_bytes(memory[address:address + size], "little")
        if name == "bus_commands":
            return True, hw.bus.commands
        if name == "sensor_state":
            s = hw.sensor
            return True, dict(streaming=s.streaming, rate_hz=s.rate_hz, filter=s.filter,
                              bias=np.asarray(s.bias, float).copy(), frames_sent=s.frames_sent)
        if name == "vanish":
            {"bus": hw.bus, "sensor": hw.sensor}[args[0]].vanish()
            return True, None
        if name == "error":
            error = hw.error
            return True, None if error is None else f"{type(error).__name__}: {error}"
        return False, f"unknown request {name!r}"
    except Exception as exc:  # noqa: BLE001 - answered, the child keeps serving
        return False, f"{type(exc).__name__}: {exc}"
