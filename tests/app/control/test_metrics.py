"""Metrics on hand-made signals whose figures are known in closed form."""

import math

import numpy as np
import pytest

from app.control.faults import FaultSet, LegFault
from app.control.metrics import (
    METRIC_KEYS,
    chattering,
    eso_peak,
    json_safe,
    onsets_of,
    peak,
    reaching_time,
    reaching_times,
    rms,
)
from app.haptics.tracking import TrackingResult


def test_square_wave_chattering_is_twice_amplitude_times_switch_rate():
    # +-A switching every sample: each step jumps 2A, so the mean rate is 2A/dt
    dt, a = 1e-3, 3.0
    t = np.arange(1000) * dt
    tau = np.where(np.arange(1000) % 2 == 0, a, -a)[:, None] * np.ones((1, 6))
    assert chattering(t, tau) == pytest.approx(2 * a / dt)
    # switching every 10 samples: 99 jumps of 2A over 999 intervals
    tau10 = np.where((np.arange(1000) // 10) % 2 == 0, a, -a)[:, None] * np.ones((1, 6))
    assert chattering(t, tau10) == pytest.approx(99 * 2 * a / dt / 999)
    # a square wave's RMS and peak are its amplitude
    assert rms(tau) == pytest.approx(a)
    assert peak(tau) == pytest.approx(a)


def test_smooth_ramp_has_the_slope_as_chattering():
    t = np.linspace(0.0, 2.0, 2001)
    tau = np.column_stack([5.0 * t, -2.0 * t])   # |slope| 5 and 2 N/s: mean 3.5
    assert chattering(t, tau) == pytest.approx(3.5)


def test_exponential_decay_reaches_one_percent_at_ln100_over_rate():
    dt, lam = 1e-4, 4.0
    t = np.arange(0, 3.0, dt)
    s = np.column_stack([np.exp(-lam * t), -2.0 * np.exp(-2 * lam * t)])
    want = np.log(100.0) / np.array([lam, 2 * lam])
    np.testing.assert_allclose(reaching_times(t, s), want, atol=2 * dt)
    assert reaching_time(t, s) == pytest.approx(want[0], abs=2 * dt)   # worst axis


def test_a_late_excursion_moves_the_reaching_time_and_no_settling_is_inf():
    t = np.arange(0, 2.0, 1e-3)
    s = np.exp(-10 * t)
    s[(t >= 1.0) & (t < 1.2)] = 0.5          # leaves the band until 1.2 s
    assert reaching_time(t, s) == pytest.approx(1.2, abs=1e-3)
    assert reaching_time(t, np.cos(t)[:, None] + 2.0) == math.inf
    assert json_safe({"reaching_time_s": math.inf})["reaching_time_s"] is None


def test_reaching_is_timed_before_the_fault_on_axes_that_start_off_the_surface():
    t = np.arange(0, 4.0, 1e-3)
    s = np.column_stack([0.02 * np.exp(-10 * t), 1e-5 * np.cos(t)])  # axis 1 starts on it
    s[t >= 2.0, 0] = 0.01                                              # a fault at 2 s
    assert reaching_time(t, s) == math.inf
    want = math.log(100) / 10
    assert reaching_time(t, s, t_end=2.0, min_s0=1e-3) == pytest.approx(want, abs=1e-3)
    assert reaching_time(t, s[:, 1:], min_s0=1e-3) == 0.0


def test_eso_peak_looks_only_after_onsets():
    t = np.arange(0, 10.0, 1e-3)
    x3 = np.zeros((len(t), 6))
    x3[(t > 1.0) & (t < 1.1), 2] = 9.0       # before the onset: ignored
    x3[(t > 5.2) & (t < 5.3), 4] = -3.0      # inside [5, 5.5)
    x3[(t > 5.6) & (t < 5.7), 4] = 7.0       # after the window: ignored
    assert eso_peak(t, x3, (5.0,)) == pytest.approx(3.0)
    assert eso_peak(t, x3, ()) == 0.0
    assert eso_peak(t, x3, (20.0,)) == 0.0


def test_tracking_metrics_has_all_keys_from_a_result():
    n, dt = 500, 1e-3
    t = np.arange(n) * dt
    z = np.zeros((n, 6))
    tau = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)[:, None] * np.ones((1, 6))
    s = 0.01 * np.exp(-20 * t)[:, None] * np.ones((1, 6))
    x3 = z.copy()
    x3[300, 0] = 4.0
    r = TrackingResult("x", t, z, z, z, False, tau, tau, s, z, x3, z, np.zeros(n, bool))
    faults = FaultSet((LegFault(1, start=0.25), LegFault(2, start=0.25)))
    assert onsets_of(faults) == (0.25,)
    m = r.metrics(onsets_of(faults))
    assert tuple(m) == METRIC_KEYS
    assert all(isinstance(v, float) for v in m.values())
    assert m["chattering_n_per_s"] == pytest.approx(2.0 / dt)
    assert m["reaching_time_s"] == pytest.approx(math.log(100) / 20, abs=dt)
    assert m["eso_peak"] == 4.0
    assert r.metrics()["eso_peak"] == 0.0


def test_samples_after_a_safe_stop_are_left_out():
    from app.control.metrics import signal_metrics

    t = np.arange(1000) * 1e-3
    tau = np.where(np.arange(1000) % 2 == 0, 1.0, -1.0)[:, None] * np.ones((1, 6))
    s = 0.01 * np.exp(-20 * t)[:, None] * np.ones((1, 6))
    x3 = np.zeros((1000, 6))
    s[600:], x3[600:], tau[600:] = np.nan, np.nan, 0.0   # tripped at 0.6 s: forces off
    m = signal_metrics(t, tau, s, x3)
    assert m["chattering_n_per_s"] == pytest.approx(2.0 / 1e-3)
    assert m["max_tau_n"] == 1.0 and math.isfinite(m["reaching_time_s"])


@pytest.mark.parametrize("chunk", [7, 1000])
def test_the_running_accumulator_equals_the_batch_figures(chunk):
    from app.control.metrics import MetricsAccumulator, signal_metrics

    rng = np.random.default_rng(3)
    n = 3000
    t = np.arange(n) * 1e-3
    tau = rng.normal(size=(n, 6)).cumsum(axis=0)
    s = np.exp(-5 * t)[:, None] * np.array([0.02, 1e-5, 0.01, 0.05, 0.03, 0.2])
    s += 1e-5 * rng.normal(size=(n, 6))
    x3 = rng.normal(size=(n, 6))
    x3[2000:2100, 3] = 50.0
    x3[2800:] = np.nan                      # a safe stop at 2.8 s
    acc = MetricsAccumulator((1.0, 2.0), chunk=chunk)
    for k in range(n):
        acc.add(t[k], tau[k], s[k], x3[k])
    want = signal_metrics(t, tau, s, x3, (1.0, 2.0))
    got = acc.value()
    assert set(got) == set(want)
    assert 0.9 < want["reaching_time_s"] < 1.0 and want["eso_peak"] == 50.0
    for key in want:
        assert got[key] == pytest.approx(want[key], rel=1e-9), key


def test_a_session_reports_the_metrics_in_metrics_json_and_the_ui_status(tmp_path):
    import json

    from app.session.headless import run_scenario
    from app.session.scenario import load_scenario, with_overrides
    from app.ui.panel import status_text

    scenario = with_overrides(load_scenario("thesis-teleop"), duration=1.5, record_viser=False)
    m = run_scenario(scenario, tmp_path).metrics
    saved = json.loads((tmp_path / "metrics.json").read_text())
    for key in METRIC_KEYS:
        assert key in m and key in saved
    assert saved["chattering_n_per_s"] > 0 and saved["max_tau_n"] >= saved["rms_tau_n"] > 0

    from app.session.build import build_engine

    engine = build_engine(scenario)
    try:
        for _ in range(200):
            engine.step()
        snap = engine.snapshot()
    finally:
        engine.device.close()
    assert set(snap.control_metrics) == set(METRIC_KEYS)
    assert "control: chattering" in status_text(snap, {})
