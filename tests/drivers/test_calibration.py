"""Counts <-> length maps."""

from __future__ import annotations

import pytest

from drivers.calibration import LegCalibration
from drivers.errors import DriverInputError


def test_two_point_map_round_trips():
    cal = LegCalibration(0, 1, 10, 4080, 0.2245, 0.3150)
    assert cal.length_m(10) == pytest.approx(0.2245)
    assert cal.length_m(4080) == pytest.approx(0.3150)
    assert all(cal.counts(cal.length_m(c)) == c for c in range(10, 4081, 7))
    assert cal.counts(0.0) == 0 and cal.counts(1.0) == 4095


def test_degenerate_maps_are_bad_input():
    with pytest.raises(DriverInputError, match="leg 2 .*counts_max"):
        LegCalibration(1, 2, 100, 100, 0.2, 0.3)
    with pytest.raises(DriverInputError, match="length_max"):
        LegCalibration(1, 2, 0, 4095, 0.3, 0.2)
