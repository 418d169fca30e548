"""Session figures: the thesis teleoperation headless, as fast as possible."""

from __future__ import annotations

from app.session.headless import run_scenario
from app.session.scenario import load_scenario, with_overrides


def mission_rtf() -> float:
    """Real-time factor of the thesis teleoperation scenario run headless to the goal."""
    scenario = with_overrides(load_scenario("thesis-teleop"), record_viser=False)
    return run_scenario(scenario)["realtime_factor"]


BENCHMARKS = {"mission_rtf": mission_rtf}
