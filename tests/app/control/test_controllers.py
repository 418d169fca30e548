"""Controllers: the compiled surface against its reference form, one interface, a
double-integrator loop."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.control.controllers import CONTROLLERS, make_controller
from app.control.gains import GAIN_PRESETS
from app.control.surface import equivalent_acceleration, surface
from app.errors import InputError
from app.model.dynamics import ConstantDynamics

G = GAIN_PRESETS["simulation"]
small = st.floats(min_value=-0.5, max_value=0.5, allow_nan=False)


@given(e=small, ed=small, xdd=small)
def test_compiled_surface_and_equivalent_acceleration_equal_the_reference_forms(e, ed, xdd):
    """Unit mass, no observer (NFTSMC from rest, so x2_hat = 0 and e_dot = Xd_dot) and
    a zero reaching law: the kernel's F is a_eq and its s is eq. 25."""
    c = make_controller("nftsmc", G.replace(k1=1e-300, k2=1e-300), ConstantDynamics(
        np.eye(6), np.zeros(6)), 1e-3)
    c.reset(np.zeros(6))
    e6, ed6 = np.full(6, e), np.full(6, ed)
    out = c.step(1e-3, np.zeros(6), e6, ed6, np.full(6, xdd), np.eye(6))
    assert out.s == pytest.approx(surface(e6, ed6, G), rel=1e-12, abs=1e-15)
    assert pytest.approx(equivalent_acceleration(e6, ed6, np.full(6, xdd), G),
                                  rel=1e-12, abs=1e-12) == out.F


def DoubleIntegrator(m=0.5):
    """Nominal model M = m I, V = 0, G = 0."""
    return ConstantDynamics(np.eye(6) * m, np.zeros(6))


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_each_controller_drives_a_double_integrator_to_the_reference(name):
    """Plant x'' = F/m_true + d with m_true = 2 m_nominal and a constant d: only the
    observers remove the offset; every controller converges."""
    dt, m_true = 1e-3, 1.0
    c = make_controller(name, G, DoubleIntegrator(0.5), dt, leg_force_limit=50.0)
    x, v = np.zeros(6), np.zeros(6)
    c.reset(x)
    J = np.eye(6)
    target = np.full(6, 0.01)
    d = np.full(6, 0.2)
    for _ in range(3000):
        out = c.step(dt, x, target, np.zeros(6), np.zeros(6), J)
        a = out.F / m_true + d
        x, v = x + v * dt + 0.5 * a * dt * dt, v + a * dt
    assert out.tau == pytest.approx(out.F)  # J = I
    bound = 2e-4 if name == "nftsmc" else 1e-6
    assert np.abs(target - x).max() < bound
    assert np.abs(out.s).max() < 5 * bound  # it arrived on the sliding surface and stays
    if name != "nftsmc":
        # x3 = d + (1/m_true - 1/m_nom) F = the lumped disturbance in acceleration
        assert out.x3_hat == pytest.approx(d + (1 / m_true - 2.0) * out.F, abs=1e-3)


def test_saturation_is_flagged_and_clipped():
    c = make_controller("proposed", G, DoubleIntegrator(), 1e-3, leg_force_limit=1.0)
    c.reset(np.zeros(6))
    out = c.step(1e-3, np.zeros(6), np.full(6, 0.05), np.zeros(6), np.zeros(6), np.eye(6))
    assert all(out.saturated) and np.abs(out.tau).max() == 1.0
    # the observer's next input is the acceleration of the clipped force
    assert c.acceleration_command == pytest.approx(out.F / 0.5)


def test_unknown_controller():
    with pytest.raises(InputError, match="unknown controller 'pid'"):
        make_controller("pid", G, DoubleIntegrator(), 1e-3)
