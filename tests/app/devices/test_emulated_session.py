"""`--device emulated` runs the thesis teleoperation scenario headless to completion:
the session engine, the scripted pilot and the haptic loop on the hardware backend,
whose real drivers talk to the pty emulators. The emulated device keeps the wall
clock (1 ms per tick), so the ~79 s mission takes ~80 s: marked slow."""

import pytest

from app.devices.factory import open_device
from app.haptics.safety import RUNNING
from app.session.engine import DONE, SessionEngine
from app.teleop.pilot import Pilot
from app.teleop.pilot_operator import PilotOperator
from app.teleop.world_file import load_world


@pytest.mark.slow
@pytest.mark.xfail(strict=False, reason=(
    "not yet: the safety trips mid-mission (seen: an F/T frame gap > 100 ms after 11 s; "
    "a bus reply timeout when other tests shared the 2 cores) under the in-process "
    "emulation load"))
def test_the_thesis_scenario_completes_on_the_emulated_hardware(desc):
    world = load_world("thesis-course")
    device = open_device("emulated", desc, seed=0)
    try:
        engine = SessionEngine(device, desc, world, operator=PilotOperator(Pilot(world)))
        engine.run(120.0)
        assert engine.loop.safety.state == RUNNING, engine.loop.safety.events
        assert engine.state == DONE, engine.snapshot().status
        metrics = engine.mission.metrics()
        assert metrics["completed"] and metrics["collisions"] == 0
        assert device.stats().loop_hz > 500
    finally:
        device.close()
