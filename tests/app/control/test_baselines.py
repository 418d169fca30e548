"""Outside baselines: computed torque and super-twisting behind the controllers' interface.

Tracking runs are on the bare plant (the thesis's platform, platform-only nominal
model) along eq. 38 for 7 s; the `simulation` faults start at 5 s.
"""

import numpy as np
import pytest

from app.control.baselines import BASELINES, ComputedTorque, SuperTwisting
from app.control.controllers import DISPLAY_NAMES, make_controller
from app.control.gains import GAIN_PRESETS
from app.errors import InputError
from app.model.dynamics import NominalDynamics
from app.reproduce.tables import TableSettings, run_table_controller

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
MODEL = NominalDynamics(0.145, (2.96e-4, 2.96e-4, 5.89e-4))


def test_make_controller_finds_the_baselines_and_names_them():
    for name, cls in (("computed-torque", ComputedTorque), ("super-twisting", SuperTwisting)):
        c = make_controller(name, GAIN_PRESETS["simulation"], MODEL, 1e-3, leg_force_limit=34.0)
        assert isinstance(c, cls) and c.name == name
        assert c.display_name == DISPLAY_NAMES[name]
    assert set(BASELINES) <= set(DISPLAY_NAMES)
    with pytest.raises(InputError, match="unknown controller 'pid'; known: .*computed-torque, "
                                         "super-twisting"):
        make_controller("pid", GAIN_PRESETS["simulation"], MODEL, 1e-3)


def _step(c, pose, xd, ad=None):
    ad = np.zeros(6) if ad is None else ad
    return c.step(1e-3, pose, xd, np.zeros(6), ad, np.eye(6))


def test_computed_torque_is_pd_plus_model_feedforward():
    g = GAIN_PRESETS["simulation"]
    c = make_controller("computed-torque", g, MODEL, 1e-3)
    pose = np.array([0.0, 0.0, 0.26, 0.0, 0.0, 0.0])
    c.reset(pose)
    e = np.array([1e-3, -2e-3, 5e-4, 1e-3, 0.0, -1e-3])
    ad = np.full(6, 0.3)
    out = _step(c, pose, pose + e, ad=ad)
    a = ad + g.ct_kp * e                     # at rest: the filtered velocity is 0
    M, V, G = MODEL.terms(pose, np.zeros(6))
    np.testing.assert_allclose(out.F, M @ a + V + G, rtol=1e-12)
    np.testing.assert_allclose(c.acceleration_command, a, rtol=1e-12)
    np.testing.assert_allclose(out.s, (g.ct_kp / g.ct_kd) * e, rtol=1e-12)
    assert not np.any(out.x3_hat)


def test_super_twisting_integrates_the_sign_and_not_while_saturated():
    g = GAIN_PRESETS["simulation"]
    c = make_controller("super-twisting", g, MODEL, 1e-3, leg_force_limit=1e6)
    pose = np.array([0.0, 0.0, 0.26, 0.0, 0.0, 0.0])
    c.reset(pose)
    e = np.array([1e-3, -1e-3, 0, 0, 0, 0])
    first = _step(c, pose, pose + e)
    sigma = g.sta_c * e
    want = g.sta_k1 * np.sqrt(np.abs(sigma)) * np.sign(sigma)
    np.testing.assert_allclose(c.acceleration_command, want, rtol=1e-12)
    np.testing.assert_allclose(first.s, sigma, rtol=1e-12)
    _step(c, pose, pose + e)                 # w = dt k2 sgn(sigma) now, plus the same terms
    np.testing.assert_allclose(c.acceleration_command - want, 1e-3 * g.sta_k2 * np.sign(sigma),
                               rtol=1e-9, atol=1e-12)
    tight = make_controller("super-twisting", g, MODEL, 1e-3, leg_force_limit=1e-3)
    tight.reset(pose)
    for _ in range(5):
        out = _step(tight, pose, pose + e)
    assert out.any_saturated and not np.any(tight._w)  # noqa: SLF001 - no wind-up


@pytest.fixture(scope="module")
def runs():
    out = {}
    for name in BASELINES:
        for faults in ("none", "simulation"):
            out[name, faults] = run_table_controller(name, TableSettings(duration=7.0,
                                                                         faults=faults))
    return out


# Stated accuracy without faults, MAE over 2-7 s (after the 20 mm initial offset in y):
# computed torque has no integral action and the platform-only model does not know the
# legs' weight, so it sags (~6 mm in z); super-twisting's integral term absorbs it.
ACCURACY = {"computed-torque": (0.01, 0.02), "super-twisting": (5e-4, 1e-3)}  # [m], [rad]


@pytest.mark.parametrize("name", list(BASELINES))
def test_baselines_track_eq38_without_faults_and_degrade_under_them(runs, name):
    clean, faulty = runs[name, "none"], runs[name, "simulation"]
    mae = np.array(list(clean.mae(t0=2.0).values()))
    pos, ang = ACCURACY[name]
    assert np.all(mae[:3] < pos) and np.all(mae[3:] < ang), dict(zip(AXES, mae))
    # the faults (from 5 s) make roll and pitch several times worse: no observer to absorb them
    before, after = clean.mae(t0=5.0), faulty.mae(t0=5.0)
    for axis in ("roll", "pitch"):
        assert after[axis] > 3 * before[axis], (axis, before[axis], after[axis])
    assert np.all(np.isfinite(faulty.tau_command))


def test_a_scenario_selects_a_baseline_and_the_bare_payload():
    from app.session.build import description_of
    from app.session.scenario import parse_scenario
    from sim.table import Table

    data = {"device": {"payload": "bare"}, "controller": {"name": "super-twisting"}}
    scenario = parse_scenario(Table(data, "s.toml"))
    assert scenario.haptic.controller == "super-twisting"
    assert description_of(scenario).payload == "bare"
    data["device"]["payload"] = "feather"
    with pytest.raises(InputError, match="s.toml: device.payload: unknown value 'feather'"):
        parse_scenario(Table(data, "s.toml"))
