"""Gain presets, overrides and the `[controller]` table."""

import numpy as np
import pytest

from app.control.controllers import CONTROLLERS, DISPLAY_NAMES
from app.control.gains import GAIN_PRESETS, GainsError, parse_controller_table
from app.control.observers import ESO1, ObserverError, eso1_hurwitz_problem
from app.errors import InputError
from sim.table import Table


def test_presets_follow_the_tables():
    sim, exp = GAIN_PRESETS["simulation"], GAIN_PRESETS["experiment"]
    assert (sim.k1, sim.k2, sim.mu, sim.r, sim.w1, sim.w2) == (5, 2000, 0.005, 1.1, 0.8, 1.1)
    assert (exp.k1, exp.k2, exp.mu) == (0.1, 400, 0.09)
    assert sim.pq == pytest.approx(21 / 19) and sim.lh == pytest.approx(27 / 19)


def test_replace_validates():
    assert GAIN_PRESETS["simulation"].replace(k2=1500).k2 == 1500
    with pytest.raises(GainsError, match="unknown gain 'k9'"):
        GAIN_PRESETS["simulation"].replace(k9=1)
    with pytest.raises(GainsError, match="1 < p/q < 2"):
        GAIN_PRESETS["simulation"].replace(p=19, q=21)
    with pytest.raises(GainsError, match="positive odd integer"):
        GAIN_PRESETS["simulation"].replace(h=20)


def table(data):
    return Table({"controller": data}, "cfg.toml").table("controller")


def test_controller_table():
    choice = parse_controller_table(table({"name": "proposed", "preset": "experiment",
                                           "overrides": {"mu": 0.02}}), tuple(CONTROLLERS))
    assert choice.name == "proposed" and choice.gains.mu == 0.02 and choice.gains.k2 == 400


@pytest.mark.parametrize("data, message", [
    ({"name": "pid"}, "cfg.toml: controller.name: unknown value 'pid'"),
    ({"name": "proposed", "overrides": {"kk2": 1}}, "controller.overrides.kk2: unknown gain"),
    ({"name": "proposed", "overrides": {"k2": "big"}},
     "controller.overrides.k2: expected a number"),
    ({"name": "proposed", "overrides": {"epsilon": 2.0}}, "epsilon: the NRL needs 0 < epsilon < 1"),
    ({"name": "proposed", "colour": "red"}, "controller.colour: unknown key"),
    ({"name": "proposed", "overrides": {"k2": 1e300}}, "controller.overrides.k2: must be in"),
    ({"name": "proposed", "overrides": {"l": 10**30}},
     "controller.overrides.l: must be an integer in"),
])
def test_controller_table_errors(data, message):
    with pytest.raises(InputError, match=message.replace("(", r"\(").replace(")", r"\)")):
        parse_controller_table(table(data), tuple(CONTROLLERS))


def test_registry_names():
    assert list(CONTROLLERS) == ["nftsmc", "ftc-nftsmc1", "proposed", "ftc-nftsmc2-qprl",
                                 "ftc-nftsmc2-dprl"]
    assert list(DISPLAY_NAMES.values()) == ["NFTSMC", "FTC-NFTSMC1", "Proposed FTC",
                                            "FTC-NFTSMC2-QPRL", "FTC-NFTSMC2-DPRL",
                                            "Computed torque", "Super-twisting"]


def test_nftsmc_velocity_filter_follows_a_mu_override_unless_set():
    sim = GAIN_PRESETS["simulation"]
    assert sim.velocity_filter_s == 0.005
    assert sim.replace(mu=0.01).velocity_filter_s == 0.01
    assert sim.replace(mu=0.01, eso2_alpha1=2.0).velocity_filter_s == 0.005
    assert sim.replace(velocity_tau=0.002).replace(mu=0.01).velocity_filter_s == 0.002
    assert GAIN_PRESETS["experiment"].velocity_filter_s == 0.09
    adj = GAIN_PRESETS["experiment-adjusted"]
    assert (adj.k1, adj.k2, adj.mu, adj.velocity_filter_s) == (0.1, 400, 0.01, 0.01)


def test_non_hurwitz_eso1_gains_are_refused_with_the_gains_named():
    with pytest.raises(GainsError, match="eso1_alpha3: gains alpha1 = 1, alpha2 = 1, alpha3 = 2 "
                                         "are not Hurwitz"):
        GAIN_PRESETS["simulation"].replace(eso1_alpha1=1.0, eso1_alpha2=1.0, eso1_alpha3=2.0)


def test_eso1_rejects_non_hurwitz_gains_and_accepts_stable_ones():
    with pytest.raises(ObserverError, match=r"ESO1 gains alpha1 = 1, alpha2 = 1, alpha3 = 2 are "
                                            r"not Hurwitz.*1 <= 2"):
        ESO1(1.0, 1.0, 2.0, 0.005)
    # the check agrees with the error dynamics' eigenvalues on a grid of gain sets
    sets = [(3, 3, 1), (1, 1, 0.9), (1, 1, 1.1), (0.5, 4, 1.9), (0.5, 4, 2.1), (2, 1, 3)]
    for a1, a2, a3 in sets:
        a = np.array([[-a1, 1, 0], [-a2, 0, 1], [-a3, 0, 0]], dtype=float)
        stable = bool(np.all(np.linalg.eigvals(a).real < 0))
        assert (eso1_hurwitz_problem(a1, a2, a3) is None) == stable, (a1, a2, a3)
        if stable:
            ESO1(a1, a2, a3, 0.005)
        else:
            with pytest.raises(ObserverError):
                ESO1(a1, a2, a3, 0.005)
