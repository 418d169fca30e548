import math

import numpy as np
import pytest

from app.haptics.admittance import Admittance, AdmittanceConfig


def analytic_step(t, F, M, B, K):
    """x(t) of M x'' + B x' + K x = F from rest (overdamped)."""
    disc = math.sqrt(B * B - 4 * M * K)
    r1, r2 = (-B + disc) / (2 * M), (-B - disc) / (2 * M)
    xs = F / K
    return xs * (1 + (r2 * math.exp(r1 * t) - r1 * math.exp(r2 * t)) / (r1 - r2))


def test_step_response_matches_the_analytic_solution(geometry):
    adm = Admittance(AdmittanceConfig(), geometry, 0.001)
    w = np.array([3.0, 0, 0, 0, 0, 0])
    worst = 0.0
    for k in range(1, 1001):
        ref = adm.step(w)
        worst = max(worst, abs(ref.pose[0] - geometry.home[0]
                               - analytic_step(k * 0.001, 3.0, 1.0, 70.0, 800.0)))
    assert worst < 1e-6
    np.testing.assert_allclose(ref.pose[1:], geometry.home[1:], atol=1e-15)


def test_constant_8_n_push_settles_at_10_mm(geometry):
    adm = Admittance(AdmittanceConfig(), geometry, 0.001)
    for _ in range(3000):
        ref = adm.step(np.array([8.0, 0, 0, 0, 0, 0]))
    assert ref.pose[0] - geometry.home[0] == pytest.approx(0.010, abs=1e-9)
    assert ref.clamped is None
    # The reported rate and acceleration belong to the same solution.
    assert abs(ref.velocity[0]) < 1e-9 and abs(ref.acceleration[0]) < 1e-6


def test_acceleration_is_consistent_with_the_model(geometry):
    adm = Admittance(AdmittanceConfig(), geometry, 0.001)
    ref = adm.step(np.array([0, 5.0, 0, 0, 0, 0.1]))
    x = ref.pose - geometry.home
    expected = (np.array([0, 5.0, 0, 0, 0, 0.1]) - np.array(adm.config.damping) * ref.velocity
                - np.array(adm.config.stiffness) * x) / np.array(adm.config.mass)
    np.testing.assert_allclose(ref.acceleration, expected, atol=1e-12)


def test_clamp_is_reported_never_silent(geometry):
    adm = Admittance(AdmittanceConfig(), geometry, 0.001)
    for _ in range(3000):
        ref = adm.step(np.array([100.0, 0, 0, 0, 0, 0]))
    assert ref.clamped == "x offset limited to +-0.03 m"
    assert ref.pose[0] - geometry.home[0] == pytest.approx(0.03)
    tight = Admittance(AdmittanceConfig(limits=(1,) * 6, workspace_margin=0.0), geometry, 0.001)
    for _ in range(3000):
        ref = tight.step(np.array([0, 0, -100.0, 0, 0, 0]))
    assert "below its minimum" in ref.clamped
    assert geometry.workspace_violation(ref.pose) is None


def test_disabled_axis_stays_home(geometry):
    adm = Admittance(AdmittanceConfig(enabled=(True, False, True, True, True, True)), geometry,
                     0.001)
    ref = adm.step(np.array([1.0, 1.0, 0, 0, 0, 0]))
    assert ref.pose[1] == geometry.home[1] and ref.pose[0] > geometry.home[0]
