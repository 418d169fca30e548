"""`--device emulated` runs the thesis teleoperation scenario headless to completion:
the session engine, the scripted pilot and the haptic loop on the hardware backend,
whose real drivers talk through ptys to the emulators in their own process. The
emulated device keeps the wall clock (1 ms per tick), so the ~79 s mission takes
~80 s: marked slow (it runs in CI: no skip, no xfail)."""

import pytest

from app.devices.emulated import EmulatedHardwareDevice
from app.session import headless
from app.session.scenario import DeviceChoice, load_scenario, with_overrides


@pytest.mark.slow
def test_the_thesis_scenario_completes_on_the_emulated_hardware(monkeypatch):
    scenario = with_overrides(load_scenario("thesis-teleop"),
                              device=DeviceChoice(backend="emulated"))
    engines = []

    def build(*args, **kwargs):
        engines.append(headless.build_engine.__wrapped__(*args, **kwargs))
        return engines[-1]

    build.__wrapped__ = headless.build_engine
    monkeypatch.setattr(headless, "build_engine", build)
    metrics = headless.run_scenario(scenario)
    device = engines[0].device
    assert isinstance(device, EmulatedHardwareDevice)
    stats = device.stats()
    print(f"emulated thesis run: {metrics['duration_s']:.1f} s in {metrics['wall_time_s']:.1f} s "
          f"wall, {stats.missed_deadlines} late periods, loop {stats.loop_hz:.0f} Hz, "
          f"bus {stats.bus_hz:.1f} Hz (computed {device.bus_rate_hz:.1f} Hz)")
    assert metrics["outcome"] == "ok", metrics["outcome"]
    assert metrics["completed"] and metrics["collisions"] == 0, metrics
    assert stats.loop_hz > 500
    assert not device.hardware.alive  # closed with the run: no emulator process left
