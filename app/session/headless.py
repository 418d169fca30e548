"""Headless runs: a scenario to completion, as fast as possible, with its outputs.

Writes into the output directory:
- metrics.json: completed, completion_time_s, collisions, min_clearance_m,
  path_length_m, mae_handle_x_m / _y_m (platform against the admittance
  reference, whole run and after the fault onset), max/mean feedback force,
  time in the influence distance, safety outcome, and the wall-clock figures
  realtime_factor and wall_time_s (the only ones that differ between runs of
  the same scenario and seed);
- timeseries.csv (`app.session.recording.COLUMNS`) and operator.npz (for replay);
- teleop.png (handle x/y and contact force over time, like the thesis's
  Figure 24) and path.png (the robot's path on the map);
- session.viser, a recording that plays back in the browser
  (`haptic-teleop playback DIR`);
- session.mcap with `record_mcap` (`app.session.mcap_recording`), for Foxglove.
"""

from __future__ import annotations

import contextlib
import json
import os
import threading
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from app.errors import InputError
from app.session.build import build_engine
from app.session.mcap_recording import McapRecorder
from app.session.recording import Recorder, column
from app.session.scenario import Scenario

WALL_CLOCK_METRICS = ("realtime_factor", "wall_time_s")
PACED_NICE = -10  # a paced run's loop thread [nice]


def run_scenario(scenario: Scenario, out: Path | None = None,
                 progress: Callable[[float, float], None] | None = None) -> dict:
    """Run `scenario` headless; write its outputs to `out` (when given); return the metrics."""
    engine = build_engine(scenario)
    recorder = Recorder(snapshot_every=33 if out is not None and scenario.record_viser else 0)
    engine.on_tick = recorder.sample
    start = time.perf_counter()
    mcap = None
    try:
        if out is not None and scenario.record_mcap:
            mcap = McapRecorder.in_dir(out, engine)
            engine.on_tick = lambda e: (recorder.sample(e), mcap.sample(e))
        with _real_time_priority(scenario.device.backend != "sim"):
            engine.run(scenario.duration, stop_at_goal=scenario.stop_at_goal,
                       progress=(lambda t: progress(t, scenario.duration)) if progress else None)
    finally:
        wall = time.perf_counter() - start
        engine.device.close()
        if mcap is not None:
            mcap.close()
    metrics = session_metrics(engine, recorder, wall)
    if out is not None:
        write_outputs(out, engine, recorder, metrics)
    return metrics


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


def session_metrics(engine, recorder: Recorder, wall_s: float) -> dict:
    data = recorder.table()
    m = dict(engine.mission.metrics())
    err_x, err_y = np.abs(column(data, "err_x")), np.abs(column(data, "err_y"))
    running = column(data, "safety") == 0
    fault_start = min((f.start for f in engine.loop.faults.legs), default=None)
    after = running & (column(data, "t") >= fault_start) if fault_start is not None else running
    safety = engine.loop.safety
    m.update({
        "mae_handle_x_m": float(np.mean(err_x[running])) if running.any() else None,
        "mae_handle_y_m": float(np.mean(err_y[running])) if running.any() else None,
        "mae_handle_x_after_fault_m": float(np.mean(err_x[after])) if after.any() else None,
        "mae_handle_y_after_fault_m": float(np.mean(err_y[after])) if after.any() else None,
        "max_contact_force_n": float(np.max(np.hypot(column(data, "hand_fx"),
                                                     column(data, "hand_fy")))),
        "duration_s": engine.t,
        "controller": engine.snapshot().controller,
        "faults": engine.loop.faults.name,
        "seed": engine.seed,
        "outcome": "ok" if safety.running else f"safe-stop: {safety.events[0].reason}",
        "realtime_factor": engine.t / wall_s if wall_s > 0 else None,
        "wall_time_s": wall_s,
    })
    return m


def write_outputs(out: Path, engine, recorder: Recorder, metrics: dict) -> list[Path]:
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the output directory ({exc.strerror})") from None
    files = [out / "metrics.json"]
    files[0].write_text(json.dumps(metrics, indent=1) + "\n")
    files += recorder.write(out)
    from app.session.plots import plot_path, plot_teleop

    data = recorder.table()
    files.append(plot_teleop(out / "teleop.png", data))
    files.append(plot_path(out / "path.png", engine.world_spec, data))
    if recorder.snapshots:
        from app.session.viser_recording import write_viser_recording

        files.append(write_viser_recording(out / "session.viser", engine.desc,
                                           engine.world_spec, recorder.snapshots,
                                           recorder.snapshot_every * engine.device.period))
    return files
