"""The session engine in its own process, paced at 1 kHz; snapshots out, commands in.

    main process (viser, 30 Hz UI)              engine process (spawned)
    EngineProcess.send(Start())   -- Queue -->  dispatch(engine, Start(), spec)
    EngineProcess.latest()  <-- shared memory --  snapshot + timing, ~30 Hz

Commands are the frozen dataclasses of `app.session.commands`, applied by type.
Why a process: in one process the GIL lets viser's setters push the 1 kHz
loop's period p99 to about 5 ms (docs/ui.md).
Snapshots cross in an `app.session.snapshot_channel.SnapshotChannel` (latest
wins; the writer never blocks on a slow reader). The simulated device is paced
to absolute deadlines (sleep, then a short spin); hardware devices pace
themselves in `step()`. The ticking thread runs at a real-time priority where the
OS allows it (`app.session.priority`).

An engine whose UI process died without a word (`kill -9`) notices within a
snapshot period, e-stops and exits: never a real-time loop driving a device
that nobody watches. The engine process may die too (a crash in a tick,
`kill -9`, the OOM killer):
`EngineProcess.death` then says how, from the last word the process wrote
(an exception) or from its exit code, and `restart()` starts a fresh one.
"""

from __future__ import annotations

import dataclasses
import multiprocessing as mp
import os
import queue
import signal
import threading
import time
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from app.errors import InputError
from app.session.commands import (
    ClearFaults,
    Command,
    CommandSink,
    EStop,
    InjectFaults,
    LoadScenario,
    Pause,
    Quit,
    ReleaseHand,
    Reset,
    SetController,
    SetFeedback,
    SetHandTarget,
    SetLegFault,
    SetWorld,
    Start,
    UseLiveHand,
)
from app.session.snapshot_channel import SnapshotChannel

if TYPE_CHECKING:   # the UI process imports this module; the engine's imports are heavy
    from app.devices.haptic_device import HapticDevice
    from app.recording.snapshot import Snapshot
    from app.session.engine import SessionEngine

SPIN_S = 0.0002                    # spin the last 0.2 ms before a deadline (sleep overshoots)
MAX_LAG_S = 0.05                   # further behind than this: drop the missed deadlines
WINDOW = 1000                      # ticks in the timing statistics (1 s at 1 kHz)
START_TIMEOUT_S = 180.0            # a cold compile of the control core on 2 busy cores; a
                                   # start that crashes is seen at once, not after this


@dataclass(frozen=True)
class EngineSpec:
    """What the engine process builds: world (shipped name or file), device kind and options,
    an optional scenario file, seed, snapshot rate [Hz]."""

    world: str = "thesis-course"
    device: str = "sim"
    device_options: tuple[tuple[str, object], ...] = ()   # open_device keyword arguments
    scenario: str | None = None
    seed: int = 0
    publish_hz: float = 30.0


def engine_from_spec(spec: EngineSpec, device: HapticDevice | None = None) -> SessionEngine:
    """A `SessionEngine` for `spec` (re-using `device` when given, e.g. on a world change).

    With a scenario file its whole session (device, controller, faults, world,
    operator) is built; otherwise the default scenario on `spec.world` with a live hand.
    """
    from app.devices.factory import open_device
    from app.session.build import build_engine, description_of
    from app.session.scenario import default_scenario, load_scenario, with_overrides

    if spec.scenario:
        return build_engine(load_scenario(spec.scenario), device=device)
    scenario = with_overrides(default_scenario(), world=spec.world, seed=spec.seed)
    if device is None:
        options: dict[str, Any] = dict(spec.device_options)  # open_device checks each one
        device = open_device(spec.device, description_of(scenario), seed=spec.seed, **options)
    return build_engine(scenario, device=device)


def dispatch(engine: SessionEngine, command: object, spec: EngineSpec) -> SessionEngine:
    """Apply one command to `engine`; returns the engine (a new one for `SetWorld` and
    `LoadScenario`, built on the same device).

    Bad commands (and anything that is not a `Command`) become an `error: ...` event in
    the snapshot, never a crash.
    """
    try:
        match command:
            case SetWorld(name=name):
                engine.device.forces_off()
                return engine_from_spec(dataclasses.replace(spec, world=name, scenario=None),
                                    device=engine.device)
            case LoadScenario(path=path):
                engine.device.forces_off()
                return engine_from_spec(dataclasses.replace(spec, scenario=path),
                                    device=engine.device)
            case _:
                apply(engine, command)
    except (InputError, KeyError, TypeError, ValueError) as exc:
        engine.events.append(f"error: {type(command).__name__}: {exc}")
    return engine


def apply(engine: SessionEngine, command: object) -> None:
    """One command that keeps the engine, by its type; an `InputError` for anything else."""
    from app.control.faults import FAULT_PRESETS

    match command:
        case Start():
            engine.start()
        case Pause():
            engine.pause()
        case Reset():
            engine.reset()
        case EStop(reason=reason):
            engine.estop(reason)
        case SetController(name=name, preset=preset):
            engine.set_controller(name, preset)
        case InjectFaults(preset=preset):
            if preset not in FAULT_PRESETS:
                raise InputError(f"unknown fault preset {preset!r}; known: "
                                 f"{', '.join(FAULT_PRESETS)}")
            engine.inject_faults(FAULT_PRESETS[preset])
        case ClearFaults():
            engine.clear_faults()
        case SetLegFault(leg=leg, rho=rho, bias=bias):
            engine.set_leg_fault(leg, rho, bias)
        case SetFeedback(enabled=enabled, gain=gain):
            engine.set_feedback(enabled, gain)
        case SetHandTarget(offset=offset):
            engine.set_hand_target(tuple(offset))
        case ReleaseHand():
            engine.release_hand()
        case UseLiveHand():
            engine.set_operator(None)
        case _:
            raise InputError(f"unknown command {command!r}; send one of the dataclasses of "
                             "app.session.commands")


class LoopTimer:
    """Tick durations and start-to-start periods over the last `WINDOW` ticks [s]."""

    def __init__(self) -> None:
        self.durations = np.zeros(WINDOW)
        self.periods = np.zeros(WINDOW)
        self.n = 0
        self.overruns = 0
        self._prev: float | None = None

    def record(self, t_start: float, t_end: float) -> None:
        i = self.n % WINDOW
        self.durations[i] = t_end - t_start
        self.periods[i] = t_start - self._prev if self._prev is not None else 0.0
        self._prev = t_start
        self.n += 1

    def stats(self) -> dict[str, Any]:
        k = min(self.n, WINDOW)
        if k < 2:
            return {"loop_rate_hz": 0.0, "tick_p50_ms": 0.0, "tick_p99_ms": 0.0,
                    "period_p99_ms": 0.0, "period_max_ms": 0.0, "overruns": self.overruns}
        d, p = self.durations[:k], self.periods[:k]
        p = p[p > 0]
        p50, p99 = np.percentile(d, (50, 99)) * 1e3
        return {"loop_rate_hz": float(1.0 / p.mean()) if len(p) else 0.0,
                "tick_p50_ms": float(p50), "tick_p99_ms": float(p99),
                "period_p99_ms": float(np.percentile(p, 99) * 1e3) if len(p) else 0.0,
                "period_max_ms": float(p.max() * 1e3) if len(p) else 0.0,
                "overruns": self.overruns}


def publish(channel: SnapshotChannel, engine: SessionEngine, timer: LoopTimer,
            scheduling: str) -> None:
    stats: dict[str, Any] = timer.stats()
    stats["scheduling"] = scheduling
    snap = dataclasses.replace(engine.snapshot(), loop_rate_hz=stats["loop_rate_hz"],
                               tick_p50_ms=stats["tick_p50_ms"],
                               tick_p99_ms=stats["tick_p99_ms"])
    channel.write((snap, stats))


def serve(spec: EngineSpec, commands: mp.Queue, shm_name: str, stop: threading.Event,
          ready: threading.Event) -> None:
    """The engine process: build, then tick at the device period until `stop` or `Quit`."""
    from app.session.priority import raise_priority

    signal.signal(signal.SIGINT, signal.SIG_IGN)   # the main process orders the shutdown
    channel = SnapshotChannel(shm_name)
    try:
        engine = engine_from_spec(spec)
    except InputError as exc:
        channel.write(("error", str(exc)))
        ready.set()
        channel.close()
        return
    except Exception as exc:   # a crash while building: the UI says why, then the traceback
        channel.write(("died", f"{type(exc).__name__}: {exc}"))
        channel.close()
        raise
    paced = spec.device == "sim"
    period = engine.device.period
    every = max(1, int(round(1.0 / (spec.publish_hz * period))))
    timer = LoopTimer()
    scheduling = raise_priority()   # after the build: compiling never runs real-time
    parent = os.getppid()
    publish(channel, engine, timer, scheduling)
    ready.set()
    deadline = time.perf_counter()
    failure: str | None = None
    try:
        while not stop.is_set():
            while True:
                try:
                    command = commands.get_nowait()
                except queue.Empty:
                    break
                if isinstance(command, Quit):
                    stop.set()
                    break
                engine = dispatch(engine, command, spec)
            t0 = time.perf_counter()
            engine.step()
            timer.record(t0, time.perf_counter())
            if timer.n % every == 0:
                publish(channel, engine, timer, scheduling)
                if os.getppid() != parent:
                    break   # the UI died without a word (kill -9): safe state, then exit
            if not paced:
                continue
            deadline += period
            now = time.perf_counter()
            if now - deadline > MAX_LAG_S:
                timer.overruns += 1
                deadline = now
            elif deadline - now > SPIN_S:
                time.sleep(deadline - now - SPIN_S)
            while time.perf_counter() < deadline:
                pass
    except Exception as exc:   # dying anyway: leave the UI its cause, then the traceback
        failure = f"{type(exc).__name__}: {exc}"
        raise
    finally:
        engine.estop("engine process stopping")
        publish(channel, engine, timer, scheduling)
        if failure:
            channel.write(("died", failure))
        engine.device.close()
        channel.close()


class EngineHandle(CommandSink, Protocol):
    """What the UI asks of the engine (an `EngineProcess`, or a test's stand-in)."""

    spec: EngineSpec
    current: tuple[Snapshot, dict[str, Any]]   # the newest (snapshot, timing) read

    @property
    def alive(self) -> bool:
        """Whether the engine process runs."""

    def latest(self) -> tuple[Snapshot, dict[str, Any]] | None:
        """A new (snapshot, timing) since the last call, else None."""

    def note_death(self) -> str | None:
        """How the engine died, if it did without being told to; else None."""

    def restart(self) -> None:
        """A fresh engine (InputError or RuntimeError if it cannot start)."""

    def shutdown(self) -> None:
        """E-stop, stop and join the engine."""


class EngineProcess:
    """Handle on the engine process, used by the main (UI) process (an `EngineHandle`).

    `send(command)` queues an `app.session.commands.Command`; `latest()` returns
    (Snapshot, timing dict) when a new one arrived, else None; `shutdown()` e-stops,
    stops and joins. `death` describes an engine that stopped without being told to (else None);
    `deaths` lists every such death of this handle; `restart()` starts a new one.
    """

    def __init__(self, spec: EngineSpec = EngineSpec(), timeout_s: float = START_TIMEOUT_S) -> None:
        self.spec = spec
        self.timeout_s = timeout_s
        self.deaths: list[str] = []
        self._starts = 0                 # processes started; at most one death each
        self._open = self._reading = False
        self._lock = threading.Lock()    # the frame thread reads while a restart swaps
        self._start()

    def _start(self) -> None:
        """Spawn and wait for the first snapshot. Meanwhile `latest()` reads nothing (the
        frame thread must not take the first snapshot, which becomes `current`)."""
        ctx = mp.get_context("spawn")
        channel, commands = SnapshotChannel(), ctx.Queue()
        stop, ready = ctx.Event(), ctx.Event()
        process = ctx.Process(target=serve, name="haptic-engine", daemon=True,
                              args=(self.spec, commands, channel.name, stop, ready))
        process.start()
        with self._lock:
            self._starts += 1
            self.process, self.channel, self.commands, self._stop = (process, channel,
                                                                     commands, stop)
            self._open, self._reading, self._last_word = True, False, None
        end = time.monotonic() + self.timeout_s
        while not ready.wait(0.05):
            if not process.is_alive() or time.monotonic() > end:
                last = channel.read()   # its last word, if any
                why = (last[1] if isinstance(last, tuple) and last[0] == "died"
                       else f"exit code {process.exitcode}" if not process.is_alive()
                       else "timed out")
                self._close()
                raise RuntimeError(f"engine process did not start ({why})")
        first = channel.read()
        if isinstance(first, tuple) and first[0] == "error":
            self._close()
            raise InputError(first[1])
        self.current: tuple[Snapshot, dict[str, Any]] = first
        self._reading = True

    def send(self, command: Command) -> None:
        with self._lock:
            if self.process.is_alive():
                self.commands.put(command)

    def latest(self) -> tuple[Snapshot, dict[str, Any]] | None:
        with self._lock:
            got = self.channel.read() if self._open and self._reading else None
        if isinstance(got, tuple) and got[0] == "died":
            self._last_word = got[1]
            return None
        if got is not None:
            self.current = got
        return got

    @property
    def alive(self) -> bool:
        return self.process.is_alive()

    @property
    def death(self) -> str | None:
        """How the engine process ended, if nobody asked it to; else None."""
        if self.process.is_alive() or self._stop.is_set():
            return None
        self.latest()   # its last word, if it had the time to say one
        code = self.process.exitcode
        if self._last_word:
            return f"{self._last_word} (exit code {code})"
        if code is not None and code < 0:
            return f"killed by {signal.Signals(-code).name}"
        return f"exit code {code}"

    def note_death(self) -> str | None:
        """The death, counted once in `deaths`; None while the engine runs."""
        death = self.death
        if death is not None and len(self.deaths) < self._starts:
            self.deaths.append(death)
        return death

    def restart(self) -> None:
        """A fresh engine process on the original spec (after a death, or to start over).

        Raises InputError or RuntimeError if it cannot start; the handle then stays dead.
        """
        self.note_death()
        self.shutdown()
        self._start()

    def shutdown(self, timeout_s: float = 5.0) -> None:
        """Device to its safe state first (e-stop), then stop the loop, then close."""
        if self.process.is_alive():
            self.commands.put(EStop("shutdown"))
            time.sleep(0.05)
            self.commands.put(Quit())
            self._stop.set()
            self.process.join(timeout_s)
            if self.process.is_alive():
                self.process.terminate()
                self.process.join(1.0)
        self._close()

    def _close(self) -> None:
        self._stop.set()
        with self._lock:
            if not self._open:
                return
            self._open = False
        if self.process.is_alive():
            self.process.terminate()
            self.process.join(1.0)
        self.commands.close()
        self.commands.join_thread()
        self.channel.close()
