"""Reaching laws (eq. 13-15, 24): symmetry, zero, k3 at |s| = 1, the finite-time bound."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.control import reaching_laws as rl
from app.reproduce.tables import FIG5_PARAMS, fig5_laws

P = FIG5_PARAMS
LAWS = fig5_laws()
s_values = st.floats(min_value=-50, max_value=50, allow_nan=False)


@pytest.mark.parametrize("law", list(LAWS))
@given(s=s_values)
def test_odd_symmetry(law, s):
    assert LAWS[law](-s) == pytest.approx(-LAWS[law](s), rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("law", list(LAWS))
def test_zero_at_zero_and_attracting(law):
    assert LAWS[law](0.0) == 0.0
    s = np.array([-5.0, -1.0, -0.01, 0.01, 1.0, 5.0])
    assert np.all(LAWS[law](s) * s < 0)  # ds/dt opposes s: V = s^2/2 decreases (eq. 17)


def test_k3_is_2k1_at_unit_s_and_grows_with_s():
    k3 = rl.nrl_k3(np.array([-1.0, 1.0]), P["k1"], P["epsilon"], P["c"])
    assert k3 == pytest.approx([2 * P["k1"]] * 2, rel=1e-15)
    k3s = rl.nrl_k3(np.array([0.0, 0.5, 1.0, 5.0, 50.0]), P["k1"], P["epsilon"], P["c"])
    assert np.all(np.diff(k3s) > 0)
    assert k3s[-1] < 2 * P["k1"] / P["epsilon"]  # bounded by 2 k1 / eps as |s| -> inf


def test_g_switches_at_one():
    assert rl.nrl_g(np.array([0.0, 0.999, 1.0, -1.0, -3.0]), 1.5).tolist() == [1, 1, 1.5, 1.5, 1.5]


@given(s=s_values)
def test_compiled_reaching_terms_equal_the_vectorized_laws(s):
    """The control kernel's term is minus the law's ds/dt (`app.core.sliding_mode`)."""
    from app.control.controllers import _pack_gains
    from app.control.gains import Gains
    from app.core import sliding_mode as sm

    g = Gains(k1=P["k1"], k2=P["k2"], epsilon=P["epsilon"], c=P["c"], eta=P["eta"],
              r=P["r"], w1=P["w1"], w2=P["w2"])
    prm = _pack_gains(g, None)
    args = (P["k1"], P["k2"], P["epsilon"], P["c"], P["eta"], P["r"])
    laws = {sm.NRL: -float(rl.nrl(s, *args)),
            sm.QPRL: -float(rl.qprl(s, P["k1"], P["k2"], P["w1"])),
            sm.DPRL: -float(rl.dprl(s, P["k1"], P["k2"], P["w1"], P["w2"]))}
    for law, expected in laws.items():
        assert sm.reaching_term(law, prm, s) == pytest.approx(expected, rel=1e-12, abs=1e-12)


@pytest.mark.parametrize("sigma", [0.1, 0.01, 0.001])
@pytest.mark.parametrize("s0", [10.0, -10.0])
def test_nrl_meets_the_finite_time_bound_from_10(s0, sigma):
    t, s = rl.integrate(LAWS["NRL"], s0, 3.0, 1e-3)
    reached = rl.first_time_below(t, s, sigma)
    bound = rl.nrl_finite_time_bound(s0, P["k2"], P["r"], sigma)
    assert bound == pytest.approx((1 - 10 ** -0.5) / (0.5 * 4) - np.log(sigma) / 4)
    assert reached is not None and reached < bound


def test_first_time_below_interpolates():
    t = np.array([0.0, 1.0, 2.0])
    assert rl.first_time_below(t, np.array([4.0, 2.0, 0.0]), 1.0) == pytest.approx(1.5)
    assert rl.first_time_below(t, np.array([4.0, 3.0, 2.0]), 1.0) is None
