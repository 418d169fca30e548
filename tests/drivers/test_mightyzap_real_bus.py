"""The MightyZap driver on real-bus conditions: an echoing RS-485 adapter, error bytes
outside the manual's bits, driver state after factory reset and restart, a false header
in stray bytes, and the write/read gap profile against a strict (gap-enforcing) bus."""

from __future__ import annotations

import pytest

from drivers import ir_protocol as ir
from drivers.bus_timing import BACK_TO_BACK, BusProfile
from drivers.emulators.mightyzap_bus import MightyZapBusEmulator
from drivers.errors import DriverBusError, DriverInputError, DriverProtocolError, DriverTimeout
from drivers.mightyzap import MightyZapBus

TIMEOUT_S = 0.2  # generous: only the absent IDs of a scan wait it out
FAST = BusProfile(0.0, 0.0)  # protocol tests: no gaps needed on a lenient emulator


@pytest.fixture
def echoing(plant):
    with MightyZapBusEmulator(plant, ids=(1, 2, 3, 4, 5, 6), echo=True) as emu:
        yield emu


def open_bus(emu, echo, profile=FAST, **kwargs):
    return MightyZapBus(emu.path, timeout_s=TIMEOUT_S, echo=echo, profile=profile, **kwargs)


# -- echo ---------------------------------------------------------------------------------
def test_auto_detects_an_echoing_adapter_and_a_plain_one(echoing, zap_emulator):
    for emu, expected in ((echoing, True), (zap_emulator, False)):
        bus = open_bus(emu, "auto")
        assert bus.echo_on is expected
        bus.close()
    assert echoing.commands == zap_emulator.commands == 1  # the broadcast echo, unanswered


def test_with_echo_on_scan_reads_and_writes_work_on_an_echoing_bus(echoing, plant):
    bus = open_bus(echoing, "on")
    assert bus.scan(range(0, 8)) == [1, 2, 3, 4, 5, 6]
    assert bus.lost_replies == 2 * 2                              # IDs 0 and 7, retried
    bus.lost_replies = 0
    assert bus.present_positions(range(1, 7)) == [2048] * 6
    assert bus.present_voltage(2) == pytest.approx(12.0)          # a 1-byte read
    assert bus.ping(3).error == 0
    bus.sync_goal_positions({i: 1000 + 100 * i for i in range(1, 7)})
    bus.set_goal_speed(4, 500)
    bus.configure_feedback_mode(5, ir.FEEDBACK_ALL)
    bus.set_goal_current(5, 900)                                  # mode 2: answered
    bus.ping(1)
    for _ in range(300):
        plant.step(0.01)
    assert bus.present_positions(range(1, 7)) == [1000 + 100 * i for i in range(1, 7)]
    assert bus.read_register(4, ir.GOAL_SPEED) == 500
    assert bus.read_register(5, ir.GOAL_CURRENT) == 900
    assert bus.lost_replies == 0
    bus.close()


def test_an_echo_the_driver_does_not_expect_is_a_clear_protocol_error(echoing):
    bus = open_bus(echoing, "off")
    with pytest.raises(DriverProtocolError, match=r"0xF1 has bits.*--echo on"):
        bus.ping(1)
    with pytest.raises(DriverProtocolError, match=r"0xF2 has bits.*--echo on"):
        bus.present_voltage(1)
    with pytest.raises(DriverProtocolError, match="--echo on"):
        bus.scan(range(1, 3))
    bus.close()


def test_echo_on_without_an_echo_is_a_bus_error_naming_the_port(zap_emulator):
    bus = open_bus(zap_emulator, "on")
    bus.sync_goal_positions({1: 100})  # its echo may come late: checked before the next
    with pytest.raises(DriverBusError, match=f"{zap_emulator.path}.*echo mismatch.*nothing"):
        bus.sync_goal_positions({1: 200})
    bus.close()
    with pytest.raises(DriverInputError, match="echo 'yes'"):
        open_bus(zap_emulator, "yes")


def test_error_bytes_outside_the_manuals_bits_are_rejected(fake_port):
    port = fake_port([ir.encode_feedback(1, 0x40)])
    bus = MightyZapBus(port, profile=FAST)
    with pytest.raises(DriverProtocolError, match=r"ID 1 on fake: echo: error byte 0x40"):
        bus.ping(1)
    port = fake_port([ir.encode_feedback(1, ir.ERR_OVERLOAD | ir.ERR_VOLTAGE)])
    status = MightyZapBus(port, profile=FAST).ping(1)
    assert status.overload and status.voltage_error


# -- driver state after resets --------------------------------------------------------------
def test_factory_reset_after_a_broadcast_mode_2_forgets_the_mode(zap_emulator):
    bus = open_bus(zap_emulator, "off")
    bus.configure_feedback_mode(ir.BROADCAST_ID, ir.FEEDBACK_ALL)
    bus.ping(3)
    assert zap_emulator.actuator(3).feedback_mode == ir.FEEDBACK_ALL
    bus.factory_reset(3)                          # answered in mode 2, then back to mode 1
    bus.ping(3)                                   # handled in order: the reset is done
    assert zap_emulator.actuator(3).feedback_mode == ir.FEEDBACK_LOAD_ONLY
    reads = bus.port.reads
    bus.set_goal_speed(3, 321)                    # was: "no reply within 50 ms (2 attempts)"
    assert bus.port.reads == reads                # mode 1: not awaited
    assert bus.read_register(3, ir.GOAL_SPEED) == 321
    bus.set_goal_speed(4, 222)                    # ID 4 is still in mode 2: awaited
    assert bus.port.reads > reads + 1 and bus.lost_replies == 0
    bus.factory_reset(4, reset_id=True)           # now ID 0, mode 1
    assert bus.feedback_mode.get(0) == ir.FEEDBACK_LOAD_ONLY and 4 not in bus.feedback_mode
    bus.set_goal_speed(0, 100)
    assert bus.read_register(0, ir.GOAL_SPEED) == 100 and bus.lost_replies == 0
    bus.close()


def test_restart_and_factory_reset_drop_the_cached_error_byte(fake_port):
    port = fake_port([ir.encode_feedback(2, ir.ERR_OVERLOAD)])
    bus = MightyZapBus(port, profile=FAST)
    assert bus.ping(2).overload and bus.status(2).overload
    bus.restart(2)                                # clears an overload shutdown
    assert bus.status(2) is None
    port.replies.append(ir.encode_feedback(2, ir.ERR_VOLTAGE))
    bus.ping(2)
    bus.factory_reset(ir.BROADCAST_ID)
    assert bus.status(2) is None


# -- false header ----------------------------------------------------------------------------
def test_a_false_header_in_stray_bytes_does_not_stall_until_the_retry(fake_port):
    stray = bytes.fromhex("FF FF FF 07 40 12")  # claims 64 more bytes that never come
    port = fake_port([stray + ir.encode_feedback(1, 0, ir.u16(1234))])
    bus = MightyZapBus(port, timeout_s=TIMEOUT_S, retries=1, profile=FAST)
    assert bus.present_position(1) == 1234
    assert len(port.written) == 1 and bus.lost_replies == 0   # no retry was needed


def test_the_parser_resyncs_on_a_false_header_without_more_bytes():
    good = ir.encode_feedback(2, 0, ir.u16(77))
    parser = ir.IrFrameParser()
    assert parser.feed(bytes.fromhex("FF FF FF 03 C8") + good) == [ir.Frame(2, 0, ir.u16(77))]
    assert parser.bad_frames == 1
    # A header whose claim is still incomplete, with nothing valid after it, waits.
    long = ir.encode_feedback(3, 0, bytes(range(1, 8)))
    assert parser.feed(long[:7]) == []
    assert parser.feed(long[7:]) == [ir.Frame(3, 0, bytes(range(1, 8)))]


# -- gap profile against a strict bus ----------------------------------------------------------
def _cycle(bus):
    bus.sync_goal_positions({i: 2048 for i in range(1, 7)})
    bus.sync_goal_currents({i: 400 for i in range(1, 7)})
    return bus.present_positions(range(1, 7))


@pytest.mark.realtime
def test_the_default_gaps_lose_nothing_on_a_strict_bus_and_a_short_gap_is_detected(plant):
    with MightyZapBusEmulator(plant, ids=(1, 2, 3, 4, 5, 6), min_gap_s=0.003) as strict:
        bus = MightyZapBus(strict.path, timeout_s=0.05, retries=1)  # the default profile
        for _ in range(5):
            assert _cycle(bus) == [2048] * 6
        assert strict.too_soon == 0 and bus.lost_replies == 0
        assert strict.commands == 5 * 8
        bus.profile, bus.retries = BACK_TO_BACK, 0
        with pytest.raises(DriverTimeout, match="no reply"):
            for _ in range(5):
                _cycle(bus)
        assert strict.too_soon > 0 and bus.lost_replies > 0
        bus.close()
