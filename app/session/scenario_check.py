"""The UI process's check of a scenario file before the engine is told to load it.

"Run scenario" in the UI would otherwise hand the path to the engine process,
where a file its readers accept but its operator cannot run (an empty or
truncated replay, a zero period) used to kill the engine. Here it is built
first where the user typed it, and refused with an `InputError`.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.errors import InputError
from app.session.scenario import Scenario, load_scenario

# What a user's scenario file can make its operator throw before the readers learn to refuse it
# (an empty or truncated .npz, a zero period): refused here, never a dead engine.
OPERATOR_FAILURES = (ArithmeticError, LookupError, ValueError, EOFError, OSError)
PROBE_TICK_S = 1e-3   # the operator is asked for its wrench at 0 and at one tick [s]


def check_scenario(path: str | Path) -> Scenario:
    """Everything the engine's `load_scenario` builds from a file, built first in the calling
    (UI) process: the scenario, its device description, world and operator, and the
    operator's first two ticks. Returns the `Scenario`; raises `InputError`.

    Only the device is left out (the engine keeps its own). Run before sending
    `load_scenario`, so that a bad file is refused where the user typed it.
    """
    from app.session.build import description_of, make_operator
    from sim.world_file import load_world

    scenario = load_scenario(path)
    description_of(scenario)
    world = load_world(scenario.world)
    try:
        operator = make_operator(scenario, world, scenario.mapping, 1.0)
        if operator is not None:
            zero = np.zeros(6)
            for t in (0.0, PROBE_TICK_S):
                operator.hand_wrench(t, zero, zero)
    except OPERATOR_FAILURES as exc:
        raise InputError(f"scenario {str(path)!r}: its [operator] cannot run "
                         f"({type(exc).__name__}: {exc})") from None
    return scenario
