"""ESO1 (11) and ESO2 (12) on a 1-DOF double integrator x'' = u + d, six copies at once."""

import math

import numpy as np
import pytest

from app.control.observers import ESO1, ESO2, ObserverError, expm

DT = 1e-3
MU = 0.005


def observers():
    return {"ESO1": ESO1(3, 3, 1, MU), "ESO2": ESO2(1, 1, MU)}


def simulate(obs, disturbance, u=lambda t: 0.5 * math.sin(3 * t), duration=1.0, x0=0.0, v0=0.0):
    """Exact double integrator (input held over each period, as the loop applies it)."""
    obs.reset(np.full(6, x0))
    x, v = x0, v0
    out = []
    n = int(round(duration / DT))
    for k in range(n):
        t = k * DT
        a = u(t) + disturbance(t + DT / 2)  # disturbance sampled mid-step
        x, v = x + v * DT + 0.5 * a * DT * DT, v + a * DT
        x2, x3 = obs.step(DT, np.full(6, x), np.full(6, u(t)))
        out.append((t + DT, v, disturbance(t + DT), x2[0], x3[0]))
    return np.array(out)


@pytest.mark.parametrize("name", ["ESO1", "ESO2"])
def test_constant_disturbance_is_estimated_within_50_ms(name):
    r = simulate(observers()[name], lambda t: 2.0)
    after = r[r[:, 0] >= 0.05]
    # ESO1 is exact at steady state; ESO2's sampled cascade reads (a dt)^2/12 = 0.3 % low.
    assert np.abs(after[:, 4] - 2.0).max() < 0.02
    # velocity: ESO2's x2_hat is a first-order filter, reading (mu/alpha1 + dt/2) x'' low
    # (x'' up to 2.5 here: 0.014 m/s); ESO1's integrator chain is exact at steady state.
    assert np.abs(after[-100:, 3] - after[-100:, 1]).max() < (1e-6 if name == "ESO1" else 0.014)


@pytest.mark.parametrize("name, lag_bound", [("ESO1", 0.02), ("ESO2", 0.012)])
def test_sinusoidal_disturbance_is_tracked_with_small_lag(name, lag_bound):
    w = 2 * math.pi  # 1 Hz
    r = simulate(observers()[name], lambda t: 3.0 * math.sin(w * t), duration=2.0)
    after = r[r[:, 0] >= 0.2]
    err = np.abs(after[:, 4] - after[:, 2]).max()
    # a pure lag L reads at most 3 w L off: ESO1 lags ~3 mu, ESO2 ~2 mu
    assert err < 3.0 * w * lag_bound
    assert err > 0.0


def test_eso2_velocity_does_not_peak_at_a_velocity_step_eso1_overshoots():
    """The plant starts moving at 0.1 m/s; both observers start at rest (x2_hat = 0)."""
    peaks = {}
    for name, obs in observers().items():
        r = simulate(obs, lambda t: 0.0, u=lambda t: 0.0, duration=0.3, v0=0.1)
        peaks[name] = np.abs(r[:, 3]).max()
    assert peaks["ESO2"] == pytest.approx(0.1, rel=1e-3)   # no overshoot
    assert peaks["ESO1"] > 1.2 * 0.1                         # ~25 % overshoot
    assert peaks["ESO2"] < peaks["ESO1"]


def test_x3_peaks_at_a_measurement_step_are_what_the_gains_give():
    """Not the thesis's claim: with alpha = (3, 3, 1) vs (1, 1) at the same mu, ESO2's x3_hat
    peaks higher at a position step (peak ~ a1 a2 delta vs 0.23 delta / mu^2)."""
    peaks = {}
    for name, obs in observers().items():
        obs.reset(np.zeros(6))
        peaks[name] = max(abs(obs.step(DT, np.full(6, 1e-3), np.zeros(6))[1][0])
                          for _ in range(200))
    assert peaks["ESO1"] == pytest.approx(0.23 * 1e-3 / MU**2, rel=0.1)
    assert peaks["ESO2"] > peaks["ESO1"]


def test_ramp_velocity_is_exact():
    for obs in observers().values():
        obs.reset(np.zeros(6))
        for k in range(1, 400):
            x2, x3 = obs.step(DT, np.full(6, 0.05 * k * DT), np.zeros(6))
        assert x2 == pytest.approx(np.full(6, 0.05), rel=1e-6)
        assert np.abs(x3).max() < 1e-6


def test_step_size_limit_is_enforced():
    with pytest.raises(ObserverError, match="too long"):
        ESO1(3, 3, 1, MU).step(0.006, np.zeros(6), np.zeros(6))
    with pytest.raises(ObserverError, match="mu must be > 0"):
        ESO2(1, 1, 0.0)


def test_expm_matches_series_definition():
    a = np.array([[-600.0, 1, 0], [-1.2e5, 0, 1], [-8e6, 0, 0]]) * 1e-3
    from scipy.linalg import expm as ref  # test-only reference

    assert expm(a) == pytest.approx(ref(a), rel=1e-10, abs=1e-12)
