"""Cycle timing from packet sizes: the sizes match what the driver really sends."""

from __future__ import annotations

import pytest

from drivers import ir_protocol as ir
from drivers.bus_timing import (
    BACK_TO_BACK,
    BusProfile,
    CycleSpec,
    cycle_timing,
    load_exchange_bytes,
    symmetric_store_bytes,
)
from drivers.errors import DriverInputError


def test_packet_sizes_match_the_encoders():
    six = {i: ir.u16(2047) for i in range(1, 7)}
    assert symmetric_store_bytes(6) == len(ir.encode_symmetric_store(0x86, 2, six)) == 27
    assert load_exchange_bytes(2) == len(ir.encode_load(1, 0x8C, 2)) + ir.feedback_length(2)


def test_cycle_at_57600_and_115200_back_to_back():
    spec = CycleSpec(profile=BACK_TO_BACK)
    slow, fast = cycle_timing(57600, spec=spec), cycle_timing(115200, spec=spec)
    assert slow.bus_bytes == fast.bus_bytes == 27 + 6 * 18
    assert slow.cycle_s == pytest.approx(135 * 10 / 57600 + 6e-3)
    assert fast.cycle_s == pytest.approx(135 * 10 / 115200 + 6e-3)
    assert slow.sensor_s == pytest.approx(190 / 115200)


def test_the_manuals_gaps_make_the_hardware_cycle_104_ms():
    # 2 stores (5 ms after each) + 6 loads (10 ms after each) at 57600 bps.
    cycle = cycle_timing(57600, spec=CycleSpec(write_goal_current=True))
    assert cycle.cycle_s == pytest.approx(162 * 10 / 57600 + 6 * 0.011 + 2 * 0.005)
    assert cycle.cycle_s == pytest.approx(0.104, abs=0.001)
    assert cycle.max_rate_hz == pytest.approx(9.6, abs=0.1)
    shorter = CycleSpec(write_goal_current=True, profile=BusProfile(0.001, 0.002, 0.001))
    assert cycle_timing(57600, spec=shorter).max_rate_hz > 2 * cycle.max_rate_hz


def test_options_add_their_packets():
    full = cycle_timing(57600, spec=CycleSpec(read_current=True, write_goal_current=True,
                                              profile=BusProfile(0.0, 0.0, 0.0)))
    assert full.bus_bytes == 2 * 27 + 12 * 18 and full.exchanges == 12
    assert full.max_rate_hz == pytest.approx(57600 / 10 / full.bus_bytes)


def test_a_profile_outside_0_to_1000_ms_is_bad_input():
    with pytest.raises(DriverInputError, match="write_gap -5 ms"):
        BusProfile(write_gap_s=-0.005)
