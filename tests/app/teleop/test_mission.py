"""Mission success and metrics."""

from __future__ import annotations

import pytest

from app.teleop.mission import Mission

KEYS = {"completed", "completion_time_s", "collisions", "min_clearance_m", "path_length_m",
        "time_in_influence_s", "mean_feedback_force_n", "max_feedback_force_n"}


def test_success_inside_the_goal_circle_and_metrics_freeze():
    m = Mission((5.0, 0.0), 0.3, influence_distance_m=0.5)
    dt = 0.01
    for k in range(600):
        t = (k + 1) * dt
        x = 0.01 * (k + 1)                          # 1 m/s along x
        clearance = 0.4 if x < 2.0 else 1.0         # near something for the first 2 m
        force = (-3.0, 4.0) if x < 1.0 else (0.0, 0.0)
        m.update(t, dt, (x, 0.0, 0.0), clearance, force, collisions=1 if x > 3 else 0)
    out = m.metrics()
    assert set(out) == KEYS
    assert out["completed"] is True
    assert out["completion_time_s"] == pytest.approx(4.70, abs=0.011)   # first x > 4.7
    assert out["path_length_m"] == pytest.approx(4.69, abs=0.011)   # from the first sample on
    assert out["collisions"] == 1
    assert out["min_clearance_m"] == 0.4
    assert out["time_in_influence_s"] == pytest.approx(2.0, abs=0.011)
    assert out["max_feedback_force_n"] == pytest.approx(5.0)
    assert out["mean_feedback_force_n"] == pytest.approx(5.0 * 0.99 / 4.70, rel=0.01)


def test_not_completed_outside_the_goal():
    m = Mission((5.0, 5.0), 0.3)
    m.update(0.1, 0.1, (0.0, 0.0, 0.0), 2.0, 0.0, 0)
    out = m.metrics()
    assert out["completed"] is False and out["completion_time_s"] is None
    m.reset()
    assert m.metrics()["min_clearance_m"] is None
