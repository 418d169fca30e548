"""The compiled core reproduces the pure-Python tick it replaced (golden traces).

`tests/data/golden_core.npz` was recorded by `tests/data/make_golden_core.py` on
the pure-Python tick (commit a20570e), before the compiled core: 2 s of each
controller under each fault preset, through the reproduce driver (eq. 38) and
the haptic loop (Table 9's operator). Here the same script runs on the compiled
core and every channel must match.

Tolerance: |new - golden| <= TOL (1 + max |golden|) per channel, TOL = 1e-9 for
the pose, the reference and s. The two implementations differ only in rounding
(numpy's BLAS sums the observer's and the model's products in its own order,
with FMA on this CPU; the kernels sum left to right), and the observers amplify
a last-bit difference: x3_hat is a difference of terms about 1e5 times larger
than itself. Over 2 s of closed loop that reaches 2.3e-9 of the range of tau,
x2_hat and x3_hat here, so those get TOL = 1e-8 (a machine whose libm rounds a
sine differently moves them by the same order; a wrong formula moves them by
1e-3 or more).

Named difference: f_d. The pure-Python haptic loop added f_d's leg forces before
the faults, so the faulty actuators scaled it; the core adds them after the
faults, as the thesis's dynamics (eq. 8) and the reproduce driver always did.
The haptic-loop run with f_d on (`haptic-fd`) therefore differs, and the test
checks the new composition instead.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parents[2] / "data"
TOL = {"pose": 1e-9, "ref": 1e-9, "s": 1e-9, "tau": 1e-8, "tau_applied": 1e-8, "x2": 1e-8,
       "x3": 1e-8}


def _recorder():
    spec = importlib.util.spec_from_file_location("make_golden_core",
                                                  DATA / "make_golden_core.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


G = _recorder()
GOLDEN = np.load(DATA / "golden_core.npz")
CASES = [(d, c, p) for d in ("tracking", "haptic") for c in G.CONTROLLERS for p in G.PRESETS]


@pytest.mark.parametrize(("driver", "controller", "preset"), CASES)
def test_the_compiled_core_reproduces_the_golden_trace(driver, controller, preset):
    run = G.tracking if driver == "tracking" else G.haptic
    new = run(controller, preset)
    for key, values in new.items():
        ref = GOLDEN[f"{driver}/{controller}/{preset}/{key}"]
        got = values[::G.EVERY]
        assert got.shape == ref.shape, key
        bound = TOL[key] * (1.0 + np.nanmax(np.abs(ref)))
        err = np.nanmax(np.abs(got - ref))
        assert err <= bound, f"{key}: {err:.3g} > {bound:.3g}"


def test_f_d_enters_after_the_faults_not_through_the_actuators():
    """The named difference: tau_applied = (1 - rho) tau + bias + J^-T (-f_d)."""
    from app.control.faults import Disturbance
    from app.control.gains import GAIN_PRESETS
    from app.devices.simulated import SimulatedDevice
    from app.haptics.build import HapticConfig, build_loop

    desc = G.fine_description()
    faults = G.shifted("haptic")
    loop = build_loop(SimulatedDevice(desc, seed=9), desc,
                      HapticConfig(controller="proposed", gains=GAIN_PRESETS["simulation"],
                                   faults=faults, disturbance=True))
    loop.reset()
    f_d = Disturbance()
    checked = 0
    for _ in range(1500):
        s = loop.tick()
        if s.t < 0.6:
            continue
        J = loop.geometry.jacobian(s.pose)
        expected = ((1.0 - s.faults.rho) * s.tau_command + s.faults.bias
                    + np.linalg.solve(J.T, -f_d.generalized(s.t)))
        np.testing.assert_allclose(s.tau_applied, expected, rtol=0, atol=1e-12)
        checked += 1
    assert checked > 800 and any(s.faults.faulty)
    old = GOLDEN["haptic-fd/proposed/haptic/tau_applied"]
    new = G.haptic("proposed", "haptic", disturbance=True)["tau_applied"][::G.EVERY]
    assert np.nanmax(np.abs(new - old)) > 1e-6  # the old loop scaled f_d by the faults


def test_thesis_teleoperation_mission_is_unchanged(tmp_path):
    """The thesis mission completes without collision, tracking after the fault below
    0.1 mm, with the figures of the pure-Python tick within the spread of the
    encoder-quantized loop (a count boundary flips with the last bit)."""
    from app.session.headless import run_scenario
    from app.session.scenario import load_scenario

    golden = json.loads((DATA / "golden_thesis_teleop_metrics.json").read_text())
    m = run_scenario(load_scenario("thesis-teleop")).metrics
    assert m["completed"] and m["collisions"] == 0 and m["outcome"] == "ok"
    for axis in ("x", "y"):
        mae = m[f"mae_handle_{axis}_after_fault_m"]
        assert mae < 0.1e-3
        assert mae == pytest.approx(golden[f"mae_handle_{axis}_after_fault_m"], rel=0.25)
    assert m["completion_time_s"] == pytest.approx(golden["completion_time_s"], rel=0.05)
    assert m["path_length_m"] == pytest.approx(golden["path_length_m"], rel=0.05)
