"""Headless runs: a scenario to completion, as fast as possible, with its outputs.

Streams into the output directory as the run goes (memory is flat in the run's
length) and finishes when it ends or is interrupted:
- metrics.json: completed, completion_time_s, collisions, min_clearance_m,
  path_length_m, mae_handle_x_m / _y_m (platform against the admittance
  reference, whole run and after the fault onset), max/mean feedback force,
  time in the influence distance, the inner loop's chattering_n_per_s, rms_tau_n,
  max_tau_n, reaching_time_s and eso_peak (docs/metrics.md; a reaching time that
  never came is null), safety outcome, and the wall-clock figures
  realtime_factor and wall_time_s (the only ones that differ between runs of
  the same scenario and seed);
- timeseries.csv (`app.recording.timeseries.COLUMNS`, the UI recording's format too) and
  operator.npz (for replay);
- teleop.png (handle x/y and contact force over time, like the thesis's
  Figure 24) and path.png (the robot's path on the map);
- session.viser, a recording that plays back in the browser
  (`haptic-teleop playback DIR`; subsampled for long runs, see
  `app.recording.viser_file`);
- session.mcap with `record_mcap` (`app.recording.mcap_file`), for Foxglove.

`run_scenario` returns a `RunResult`: the metrics, the files, the (closed) device
and the run's safety events, so that callers need not reach into the engine.
"""

from __future__ import annotations

import contextlib
import json
import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from app.control.metrics import json_safe
from app.devices.haptic_device import HapticDevice
from app.errors import InputError, Interrupted
from app.haptics.loop import HapticSample
from app.haptics.safety import SafetyEvent
from app.interrupts import catch_interrupts
from app.output_paths import check_output_dir
from app.recording.mcap_file import McapRecorder
from app.recording.operator_file import OperatorRecorder
from app.recording.timeseries import PLOT_COLUMNS, TimeseriesRecorder
from app.recording.viser_file import ViserRecording, frame_ticks
from app.session.build import build_engine
from app.session.engine import SessionEngine
from app.session.scenario import Scenario

WALL_CLOCK_METRICS = ("realtime_factor", "wall_time_s")
PACED_NICE = -10  # a paced run's loop thread [nice]
TIMESERIES_EVERY = 10  # ticks between time-series rows (100 Hz at 1 kHz)


@dataclass(frozen=True)
class RunResult:
    """What a headless run leaves: its metrics (those of metrics.json), the files written
    into `out` (none without it), the device it ran on (closed: its safe state) and the
    safety events of the run, oldest first (times [s])."""

    metrics: dict
    files: tuple[Path, ...]
    device: HapticDevice
    safety_events: tuple[SafetyEvent, ...]


def run_scenario(scenario: Scenario, out: Path | None = None,
                 progress: Callable[[float, float], None] | None = None,
                 device: HapticDevice | None = None) -> RunResult:
    """Run `scenario` headless; stream its outputs into `out` (when given).

    device: run on this device instead of opening the scenario's (it is closed with
    the run either way). Everything is checked before any work starts (`out`, then
    the files the engine reads). SIGINT or SIGTERM stops the run after a whole tick:
    the device goes to its safe state, what was recorded is written (metrics.json
    says "interrupted at T s") and `Interrupted` is raised (the CLI exits with 130 or 143).
    """
    out = check_output_dir(out) if out is not None else None
    interrupted: Interrupted | None = None
    files: list[Path] = []
    with catch_interrupts() as interrupt:
        try:
            engine = build_engine(scenario, device)  # a signal while it starts: no output
        except BaseException:
            if device is not None:
                device.close()
            raise
        try:
            interrupt.check(0.0)
            sinks = RunSinks(out, engine, scenario)
        except BaseException:
            engine.device.close()
            raise

        def on_tick(e: SessionEngine) -> None:
            sinks.sample(e)
            interrupt.check(e.t)

        engine.on_tick = on_tick
        start = time.perf_counter()
        try:
            with _real_time_priority(scenario.device.backend != "sim"):
                engine.run(scenario.duration, stop_at_goal=scenario.stop_at_goal,
                           progress=(lambda t: progress(t, scenario.duration)) if progress
                           else None)
        except Interrupted as exc:
            interrupted = exc
            engine.estop(f"interrupted at {exc.t:.3f} s")
        except BaseException:
            sinks.discard()
            raise
        finally:
            wall = time.perf_counter() - start
            engine.device.close()  # forces off: the safe state, before anything is written
        metrics = session_metrics(engine, sinks.series, wall)
        if interrupted is not None:
            metrics["outcome"] = f"interrupted at {interrupted.t:.3f} s"
        if out is not None:
            files = write_outputs(out, engine, sinks, metrics)
        if interrupted is None and interrupt.signum is not None:  # came while writing
            interrupted = Interrupted(interrupt.signum, engine.t)
    if interrupted is not None:
        raise interrupted
    return RunResult(metrics, tuple(files), engine.device, tuple(engine.loop.safety.events))


class EngineTick:
    """The engine's last tick as an `app.recording.timeseries.RecordedState`: what its
    `snapshot()` holds for the time series, without the snapshot's cost (the path,
    the scan, the metrics)."""

    __slots__ = ("_s", "_e")

    def __init__(self, engine: SessionEngine) -> None:
        if engine.sample is None:
            raise RuntimeError("EngineTick before the engine's first tick")
        self._s: HapticSample = engine.sample
        self._e = engine

    loop_t = property(lambda self: self._s.t)
    pose = property(lambda self: self._s.pose)
    reference = property(lambda self: self._s.reference.pose)
    tracking_error = property(lambda self: self._s.tracking_error)
    handle_xy = property(lambda self: self._s.handle_offset[:2])
    wrench_hand = property(lambda self: self._s.wrench_hand)
    feedback_force = property(lambda self: self._e.feedback_force)
    tau_command = property(lambda self: self._s.tau_command)
    tau_applied = property(lambda self: self._s.tau_applied)
    rho = property(lambda self: self._s.faults.rho)
    bias = property(lambda self: self._s.faults.bias)
    safety_state = property(lambda self: self._s.safety_state)
    robot_pose = property(lambda self: self._e.world.robot_pose)
    robot_command = property(lambda self: self._e.world.command)
    robot_velocity = property(lambda self: self._e.world.robot_velocity)
    clearance = property(lambda self: self._e.world.clearance)
    collisions = property(lambda self: self._e.world.collisions)


class RunSinks:
    """Where a run's ticks go as it runs: the time series (and the metrics' sums), the
    operator's input, the .viser recording and session.mcap. Creates `out`."""

    def __init__(self, out: Path | None, engine: SessionEngine, scenario: Scenario) -> None:
        fault_start = min((f.start for f in engine.loop.faults.legs), default=None)
        period = engine.device.period
        self.viser: ViserRecording | None = None
        self.mcap: McapRecorder | None = None
        self.operator: OperatorRecorder | None = None
        self.frame_ticks = frame_ticks(scenario.duration, period)
        self.out = out
        if out is not None:
            try:
                out.mkdir(parents=True, exist_ok=True)
            except OSError as exc:
                raise InputError(f"{out}: cannot create the output directory "
                                 f"({exc.strerror})") from None
        self._csv = (out / "timeseries.csv").open("w") if out is not None else None
        self.series = TimeseriesRecorder(self._csv, fault_start=fault_start)
        try:
            if out is not None:
                self.operator = OperatorRecorder(out)
            if out is not None and scenario.record_viser:
                self.viser = ViserRecording(out / "session.viser", engine.desc,
                                            engine.world_spec, self.frame_ticks * period)
            if out is not None and scenario.record_mcap:
                self.mcap = McapRecorder.in_dir(out, engine)
        except BaseException:
            self.discard()
            raise

    def sample(self, engine: SessionEngine) -> None:
        if self.operator is not None:
            self.operator.add(engine.loop.hand_wrench_applied)
        if (engine.ticks - 1) % TIMESERIES_EVERY == 0:
            self.series.add(EngineTick(engine))
        if self.viser is not None and (engine.ticks - 1) % self.frame_ticks == 0:
            self.viser.add(engine.snapshot())
        if self.mcap is not None:
            self.mcap.sample(engine)

    def close(self, period: float) -> list[Path]:
        """Finish timeseries.csv and operator.npz; the files written."""
        if self._csv is None or self.operator is None or self.out is None:
            return []
        self.series.flush()
        self._csv.close()
        return [self.out / "timeseries.csv", self.operator.close(period)]

    def discard(self) -> None:
        """Close the files after a failure (the time series is kept as far as it got)."""
        if self._csv is not None:
            self.series.flush()
            self._csv.close()
        if self.operator is not None:
            self.operator.discard()
        if self.viser is not None:
            self.viser.discard()
        if self.mcap is not None:
            self.mcap.close()


@contextlib.contextmanager
def _real_time_priority(paced: bool, nice: int = PACED_NICE):
    """A paced device (the hardware backends wait for the wall clock in `step`) runs
    this thread ahead of ordinary processes for the CPU, where allowed, as the UI's
    engine process does; restored afterwards. Unpaced (sim) runs are left alone."""
    tid = threading.get_native_id()
    try:
        before = os.getpriority(os.PRIO_PROCESS, tid) if paced else None
        if paced:
            os.setpriority(os.PRIO_PROCESS, tid, nice)  # this thread only, on Linux
    except OSError:
        before = None  # not allowed: the default priority
    try:
        yield
    finally:
        if before is not None:
            with contextlib.suppress(OSError):
                os.setpriority(os.PRIO_PROCESS, tid, before)


def session_metrics(engine: SessionEngine, series: TimeseriesRecorder, wall_s: float) -> dict:
    m = dict(engine.mission.metrics())
    m.update(series.stats.metrics())
    m.update(json_safe(engine.control_metrics.value()))  # docs/metrics.md
    safety = engine.loop.safety
    m.update({
        "duration_s": engine.t,
        "controller": engine.snapshot().controller,
        "faults": engine.loop.faults.name,
        "seed": engine.seed,
        "outcome": "ok" if safety.running else f"safe-stop: {safety.events[0].reason}",
        "realtime_factor": engine.t / wall_s if wall_s > 0 else None,
        "wall_time_s": wall_s,
    })
    return m


def write_outputs(out: Path, engine: SessionEngine, sinks: RunSinks, metrics: dict
                  ) -> list[Path]:
    """Finish the streamed files and write metrics.json and the figures into `out`."""
    from app.session.plots import plot_path, plot_teleop

    files = [out / "metrics.json"]
    files[0].write_text(json.dumps(metrics, indent=1) + "\n")
    files += sinks.close(engine.device.period)
    trace = sinks.series.trace.table()
    files.append(plot_teleop(out / "teleop.png", trace, PLOT_COLUMNS))
    files.append(plot_path(out / "path.png", engine.world_spec, trace, PLOT_COLUMNS))
    if sinks.viser is not None:
        files.append(sinks.viser.close())
    if sinks.mcap is not None:
        files.append(sinks.mcap.close())
    return files
