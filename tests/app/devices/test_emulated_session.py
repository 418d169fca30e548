"""`--device emulated` runs the thesis teleoperation scenario headless to completion:
the session engine, the scripted pilot and the haptic loop on the hardware backend,
whose real drivers talk through ptys to the emulators in their own process. The
emulated device keeps the wall clock (1 ms per tick), so the ~79 s mission takes
~80 s: marked slow (it runs in CI: no skip, no xfail)."""

import pytest

from app.devices.emulated import EmulatedHardwareDevice
from app.session.headless import run_scenario
from app.session.scenario import DeviceChoice, load_scenario, with_overrides


@pytest.mark.slow
def test_the_thesis_scenario_completes_on_the_emulated_hardware():
    scenario = with_overrides(load_scenario("thesis-teleop"),
                              device=DeviceChoice(backend="emulated"))
    result = run_scenario(scenario)
    metrics, device = result.metrics, result.device
    assert isinstance(device, EmulatedHardwareDevice)
    stats = device.stats()
    print(f"emulated thesis run: {metrics['duration_s']:.1f} s in {metrics['wall_time_s']:.1f} s "
          f"wall, {stats.missed_deadlines} late periods, loop {stats.loop_hz:.0f} Hz, "
          f"bus {stats.bus_hz:.1f} Hz (computed {device.bus_rate_hz:.1f} Hz)")
    assert metrics["outcome"] == "ok", metrics["outcome"]
    assert metrics["completed"] and metrics["collisions"] == 0, metrics
    assert stats.loop_hz > 500
    assert not device.hardware.alive  # closed with the run: no emulator process left


def _busy_loop() -> None:
    while True:
        pass


@pytest.mark.realtime
def test_five_emulated_starts_under_a_parallel_cpu_load_never_trip():
    """The t = 0 trip: the device's reset returns only with fresh data from every actuator
    and the sensor, so the loop's checks never start on stale readings. Five short runs
    of the thesis scenario in a row, with a busy loop in another process."""
    import multiprocessing as mp

    scenario = with_overrides(load_scenario("thesis-teleop"),
                              device=DeviceChoice(backend="emulated"), duration=1.0)
    busy = mp.get_context("spawn").Process(target=_busy_loop, daemon=True)
    busy.start()
    try:
        results = [run_scenario(scenario) for _ in range(5)]
    finally:
        busy.terminate()
        busy.join(5)
    outcomes = [r.metrics["outcome"] for r in results]
    events = [(e.time, e.reason) for r in results for e in r.safety_events]
    print(f"outcomes {outcomes}, safety events {events}")
    assert not [e for e in events if e[0] < START_S], events
    assert outcomes == ["ok"] * 5, outcomes


START_S = 0.1  # "at start": during the reset's settle and tare (t = 0) or just after
