"""UI benchmarks: the 1 kHz engine loop while the UI publishes at 30 Hz, and one UI frame.

    ui_loop_p99_ms          engine loop period p99 [ms], UI at 30 Hz, no browser (target <= 1.5)
    ui_frame_ms             one UI frame's CPU time (scene, gizmo, status, plots, flush) [ms] (<= 5)
    ui_loop_p99_browser_ms  the loop's period p99 with headless Chromium connected [ms]
    ui_minimap_ms           one minimap redraw [ms] (<= 2)
    mcap_frame_ms           one frame of the Foxglove topics into MCAP [ms] (<= 0.5)

The loop runs in its own process (app.session.process); the robot is driven by a
held hand so every part of the scene changes. The p99 is the median over
one-second windows (the engine's timing window) of a `RUN_S` run.
"""

from __future__ import annotations

import statistics
import sys
import time
from collections.abc import Callable
from functools import cache
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from app.session.engine import SessionEngine

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
RUN_S = 8.0


@cache
def _measure(browser: bool) -> tuple[float, float]:
    from app.session.commands import SetHandTarget, Start
    from app.session.process import EngineProcess
    from app.ui.app import UiApp

    app = UiApp(EngineProcess(), port=0)
    ctx = pw = None
    try:
        if browser:
            sys.path.insert(0, str(ROOT / "tests" / "app" / "ui"))
            from browser import launch, open_ui
            from playwright.sync_api import sync_playwright

            pw = sync_playwright().start()
            ctx = launch(pw)
            open_ui(ctx, app.port)
        app.send(Start())
        app.send(SetHandTarget((0.012, 0.004)))
        time.sleep(1.5)
        p99s, frames = [], []
        end = time.monotonic() + RUN_S
        next_window = time.monotonic() + 1.0
        while time.monotonic() < end:
            time.sleep(0.1)
            frames.append(app.frame_cpu_ms)
            if time.monotonic() >= next_window:
                next_window += 1.0
                p99s.append(app.timing.get("period_p99_ms", float("nan")))
        return statistics.median(p99s), statistics.median(frames)
    finally:
        if ctx is not None:
            ctx.close()
        if pw is not None:
            pw.stop()
        app.close()


def _per_call_ms(fn: Callable[[], object], n: int) -> float:
    fn()
    t0 = time.perf_counter()
    for _ in range(n):
        fn()
    return (time.perf_counter() - t0) / n * 1e3


def _snapshot() -> SessionEngine:
    from app.session.process import EngineSpec, engine_from_spec

    engine = engine_from_spec(EngineSpec())
    engine.start()
    engine.set_hand_target((0.012, 0.004))
    for _ in range(1500):   # past the first scans, the robot moving
        engine.step()
    return engine


def minimap_ms() -> float:
    """One minimap redraw (numpy raster of path, scan and robot) [ms]."""
    from app.ui.minimap import render_minimap, world_background

    engine = _snapshot()
    snap, spec = engine.snapshot(), engine.world_spec
    background = world_background(spec)
    return _per_call_ms(lambda: render_minimap(background, spec, snap), 200)


def mcap_frame_ms() -> float:
    """One frame of the Foxglove topics (every topic but /scan) into an in-memory MCAP [ms]."""
    from app.recording.mcap_file import McapBuffer

    engine = _snapshot()
    snap = engine.snapshot()
    buffer = McapBuffer(engine.desc.sensor.height)
    try:
        return _per_call_ms(lambda: buffer.topics.log_frame(snap), 500)
    finally:
        buffer.close()


BENCHMARKS = {
    "ui_loop_p99_ms": lambda: _measure(False)[0],
    "ui_frame_ms": lambda: _measure(False)[1],
    "ui_loop_p99_browser_ms": lambda: _measure(True)[0],
    "ui_minimap_ms": minimap_ms,          # (<= 2: at 7.5 Hz, under 2 % of a core)
    "mcap_frame_ms": mcap_frame_ms,       # (<= 0.5: 100 Hz in a headless run)
}
