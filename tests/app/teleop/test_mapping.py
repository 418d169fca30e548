"""Handle -> (v, omega): dead zone, full scale, wheel limits, and the inverse."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from app.errors import InputError
from app.teleop.mapping import HandleMapping
from sim.robot import limit_command, wheel_speeds

M = HandleMapping()
TRAVEL = M.travel_x_m
travel = st.floats(-2 * TRAVEL, 2 * TRAVEL, allow_nan=False)


@given(x=st.floats(-0.1, 0.1).map(lambda f: f * TRAVEL),
       y=st.floats(-0.1, 0.1).map(lambda f: f * TRAVEL))
def test_zero_inside_the_dead_zone(x, y):
    assert M.command(x, y) == (0.0, 0.0)


def test_full_scale_at_full_travel_and_signs():
    r = M.robot
    assert M.command(TRAVEL, 0.0) == (pytest.approx(r.v_max), 0.0)
    assert M.command(-TRAVEL, 0.0) == (pytest.approx(-r.v_max), 0.0)
    assert M.command(0.0, TRAVEL) == (0.0, pytest.approx(r.omega_max))    # left: counter-clockwise
    assert M.command(0.0, -TRAVEL) == (0.0, pytest.approx(-r.omega_max))
    assert M.command(3 * TRAVEL, 0.0) == M.command(TRAVEL, 0.0)          # clipped beyond travel
    # Half-way between dead zone and full travel gives half speed (no expo).
    assert M.command(0.55 * TRAVEL, 0.0)[0] == pytest.approx(0.5 * r.v_max)


@given(x=travel, y=travel)
def test_wheel_limits_are_never_exceeded(x, y):
    v, w = M.command(x, y)
    r = M.robot
    assert abs(v) <= r.v_max + 1e-12 and abs(w) <= r.omega_max + 1e-12
    assert max(map(abs, wheel_speeds(v, w, r))) <= r.wheel_speed_max + 1e-12


def test_command_is_monotonic_in_each_axis_and_expo_is_finer_near_centre():
    xs = np.linspace(-TRAVEL, TRAVEL, 201)
    v = [M.command(x, 0.0)[0] for x in xs]
    assert np.all(np.diff(v) >= 0)
    expo = HandleMapping(expo=2.0)
    assert 0 < expo.command(0.4 * TRAVEL, 0.0)[0] < M.command(0.4 * TRAVEL, 0.0)[0]
    assert expo.command(TRAVEL, 0.0)[0] == pytest.approx(M.robot.v_max)


@given(v=st.floats(-0.4, 0.4), w=st.floats(-4.0, 4.0), expo=st.sampled_from([1.0, 1.5, 2.0]))
def test_handle_for_inverts_command(v, w, expo):
    m = HandleMapping(expo=expo)
    x, y = m.handle_for(v, w)
    assert abs(x) <= m.travel_x_m + 1e-15 and abs(y) <= m.travel_y_m + 1e-15
    want = limit_command(v, w, m.robot)
    got = m.command(x, y)
    assert got == (pytest.approx(want[0], abs=1e-9), pytest.approx(want[1], abs=1e-9))


def test_zero_maps_to_centre_and_bad_config_is_an_input_error():
    assert M.handle_for(0.0, 0.0) == (0.0, 0.0)
    with pytest.raises(InputError, match="dead_zone"):
        HandleMapping(dead_zone=1.0)
    with pytest.raises(InputError, match="travel"):
        HandleMapping(travel_x_m=0.0)
    with pytest.raises(InputError, match="expo"):
        HandleMapping(expo=0.5)
