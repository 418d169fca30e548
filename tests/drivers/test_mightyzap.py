"""The MightyZap driver against the bus emulator on a pty: every command round trip,
feedback modes and broadcast (no read attempted where no reply comes), and faults."""

from __future__ import annotations

import time

import pytest

from drivers import ir_protocol as ir
from drivers.errors import DriverChecksumError, DriverInputError, DriverPortError, DriverTimeout
from drivers.mightyzap import MightyZapBus

TIMEOUT_S = 0.05


@pytest.fixture
def bus(zap_emulator):
    bus = MightyZapBus(zap_emulator.path, timeout_s=TIMEOUT_S, retries=1)
    yield bus
    bus.close()


def settle(bus, plant, seconds=2.0):
    """Make sure the emulator handled every packet sent, then run the plant."""
    bus.ping(1)  # the bus is ordered: once this is answered, earlier packets were handled
    for _ in range(int(seconds / 0.01)):
        plant.step(0.01)


def test_scan_finds_the_ids_and_only_them(bus):
    assert bus.scan(range(0, 9)) == [1, 2, 3, 4, 5, 6]


def test_typed_reads(bus, zap_emulator):
    assert bus.present_positions(range(1, 7)) == [2048] * 6
    assert bus.present_voltage(3) == pytest.approx(12.0)
    assert 25 <= bus.present_current(2) < 50  # idle draw, holding
    assert bus.is_moving(1) is False
    assert bus.read_register(1, ir.FIRMWARE_VERSION) == 21
    assert bus.read_register(4, ir.ID) == 4
    assert bus.read_register(1, ir.GOAL_CURRENT) == 800  # copied from the current limit


def test_goal_position_speed_current_and_force(bus, zap_emulator, plant):
    bus.set_goal_speed(2, 1023)
    bus.set_goal_current(2, 1600)
    bus.set_goal_position(2, 3000)
    assert bus.port.reads == 0  # mode 1: none of these is answered
    settle(bus, plant)
    assert bus.present_position(2) == 3000
    assert bus.read_register(2, ir.GOAL_CURRENT) == 1600
    bus.set_force(2, False)
    assert bus.read_register(2, ir.FORCE_ON_OFF) == 0
    assert bus.present_current(2) == 0
    bus.set_goal_position(2, 100)  # a goal position turns force back on
    assert bus.read_register(2, ir.FORCE_ON_OFF) == 1


def test_symmetric_store_moves_all_six_and_waits_for_nothing(bus, plant):
    reads = bus.port.reads
    bus.sync_goal_positions({i: 500 * i for i in range(1, 7)})
    assert bus.port.reads == reads
    settle(bus, plant, 3.0)
    assert bus.present_positions(range(1, 7)) == [500 * i for i in range(1, 7)]


def test_broadcast_store_waits_for_nothing_even_in_mode_2(bus, zap_emulator):
    bus.configure_feedback_mode(ir.BROADCAST_ID, ir.FEEDBACK_ALL)
    bus.ping(1)
    assert all(a.feedback_mode == 2 for a in zap_emulator.actuators)
    reads = bus.port.reads
    bus.write_register(ir.BROADCAST_ID, ir.GOAL_SPEED, 300)
    bus.execute()  # broadcast by default
    assert bus.port.reads == reads
    assert bus.read_register(5, ir.GOAL_SPEED) == 300


def test_mode_2_answers_stores_and_the_driver_reads_them(bus, zap_emulator):
    bus.configure_feedback_mode(3, ir.FEEDBACK_ALL)
    assert bus.read_register(3, ir.FEEDBACK_RETURN_MODE) == 2
    reads = bus.port.reads
    bus.set_goal_speed(3, 200)
    assert bus.port.reads > reads  # now it waits for (and gets) the reply
    assert bus.status(3).error == 0


def test_mode_0_answers_only_echo(bus, zap_emulator):
    bus.configure_feedback_mode(4, ir.FEEDBACK_ECHO_ONLY)
    assert bus.ping(4).error == 0
    assert zap_emulator.actuator(4).feedback_mode == 0
    with pytest.raises(DriverInputError, match="ID 4"):
        bus.present_position(4)
    bus.set_goal_position(4, 1234)  # not answered, not awaited
    bus.ping(4)
    assert zap_emulator.actuator(4).peek(ir.GOAL_POSITION) == 1234


def test_send_and_execute(bus, zap_emulator):
    bus.send(1, ir.GOAL_SPEED.address, ir.u16(111))
    bus.ping(1)
    assert zap_emulator.actuator(1).peek(ir.GOAL_SPEED) != 111  # pending until Execution
    bus.execute(1)
    assert bus.read_register(1, ir.GOAL_SPEED) == 111


def test_restart_restores_ram_defaults(bus):
    bus.set_goal_speed(1, 10)
    bus.set_force(1, False)
    bus.restart(1)
    assert bus.read_register(1, ir.GOAL_SPEED) == 1023
    assert bus.read_register(1, ir.FORCE_ON_OFF) == 1


def test_factory_reset_keeps_or_resets_the_id(bus):
    bus.write_register(6, ir.LONG_STROKE_LIMIT, 3000)
    bus.factory_reset(6)
    assert bus.read_register(6, ir.LONG_STROKE_LIMIT) == 4095
    bus.factory_reset(6, reset_id=True)
    assert bus.scan([0, 6]) == [0]


def test_dropped_reply_is_retried_then_times_out_naming_id_and_command(bus, zap_emulator):
    zap_emulator.faults.drop_next(1, device_id=2)
    assert bus.present_position(2) == 2048  # the retry got it
    zap_emulator.faults.drop_next(2, device_id=2)
    with pytest.raises(DriverTimeout, match=r"ID 2 .*load 0x8C.*no reply.*2 attempts"):
        bus.present_position(2)


def test_corrupt_reply_is_retried_then_raises_a_checksum_error(bus, zap_emulator):
    zap_emulator.faults.corrupt_next(1)
    assert bus.present_voltage(5) == pytest.approx(12.0)
    zap_emulator.faults.corrupt_next(2)
    with pytest.raises(DriverChecksumError, match=r"ID 5 .*load 0x92"):
        bus.present_voltage(5)


def test_a_late_reply_does_not_confuse_the_next_request(bus, zap_emulator):
    zap_emulator.faults.delay_s = 2 * TIMEOUT_S
    bus.retries = 0
    with pytest.raises(DriverTimeout, match="ID 1"):
        bus.present_position(1)
    zap_emulator.faults.delay_s = 0.0
    time.sleep(2 * TIMEOUT_S)  # the late reply arrives now, unread
    assert bus.read_register(1, ir.GOAL_CURRENT) == 800


def test_vanished_port_raises_a_port_error(bus, zap_emulator):
    bus.ping(1)
    zap_emulator.vanish()
    with pytest.raises(DriverPortError, match=bus.port.path):
        bus.present_position(1)
    with pytest.raises(DriverPortError, match="write failed"):
        bus.sync_goal_positions({1: 100})


def test_missing_port_is_bad_input():
    with pytest.raises(DriverInputError, match="/dev/does-not-exist"):
        MightyZapBus("/dev/does-not-exist")


def test_out_of_range_values_are_bad_input(bus):
    with pytest.raises(DriverInputError, match="position 5000"):
        bus.set_goal_position(1, 5000)
    with pytest.raises(DriverInputError, match="read-only"):
        bus.write_register(1, ir.PRESENT_POSITION, 1)
    assert bus.port.reads == 0
