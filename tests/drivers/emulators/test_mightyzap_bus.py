"""The bus emulator's bytes where the driver cannot show them: silence for bad packets,
replies per feedback mode, stroke-limit clamping. Raw bytes over the pty."""

from __future__ import annotations

import time

import pytest
import serial

from drivers import ir_protocol as ir


@pytest.fixture
def port(zap_emulator):
    with serial.Serial(zap_emulator.path, 57600, timeout=0.05) as s:
        yield s


def exchange(port, packet: bytes, n: int = 64) -> bytes:
    port.reset_input_buffer()
    port.write(packet)
    return port.read(n)


def test_echo_reply_is_the_worked_packet(port, zap_emulator):
    zap_emulator.actuators[0]._poke(ir.ID, 0)
    assert exchange(port, bytes.fromhex("FF FF FF 00 02 F1 0C")) == \
        bytes.fromhex("FF FF FF 00 02 00 FD")


@pytest.mark.parametrize("packet", [
    bytes.fromhex("FF FF FF 01 04 F2 8C 02 7B"),  # bad checksum (7A is right)
    ir.encode_packet(1, 0xF9),                      # undocumented instruction
    ir.encode_load(1, 0xFF, 2),                     # load past address 0xFF
    ir.encode_load(1, 0x8C, 0),                     # load of no bytes
    ir.encode_echo(ir.BROADCAST_ID),                # broadcast is never answered
    ir.encode_echo(7),                              # no actuator with ID 7
], ids=["checksum", "0xF9", "past-0xFF", "length-0", "broadcast", "absent-id"])
def test_silence(port, packet):
    assert exchange(port, packet) == b""


def test_mode_2_answers_restart_and_factory_reset(port, zap_emulator):
    zap_emulator.actuator(2)._poke(ir.FEEDBACK_RETURN_MODE, 2)
    assert exchange(port, ir.encode_restart(2)) == ir.encode_feedback(2, 0)
    assert exchange(port, ir.encode_factory_reset(2, ir.RESET_ID)) == ir.encode_feedback(2, 0)
    assert zap_emulator.actuators[1].device_id == 0
    assert zap_emulator.actuators[1].feedback_mode == 1  # EEPROM default again
    assert exchange(port, ir.encode_restart(0)) == b""


def test_goal_position_is_clamped_to_the_stroke_limits(port, zap_emulator):
    port.write(ir.encode_store(3, ir.LONG_STROKE_LIMIT.address, ir.u16(3000)))
    port.write(ir.encode_store(3, ir.GOAL_POSITION.address, ir.u16(4000)))
    exchange(port, ir.encode_echo(3))
    assert zap_emulator.actuator(3).peek(ir.GOAL_POSITION) == 3000


def test_load_may_span_registers(port):
    reply = exchange(port, ir.encode_load(1, ir.PRESENT_POSITION.address, 7))
    frame = ir.decode_frame(reply)
    assert len(frame.params) == 7 and frame.params[6] == 120  # ... up to present voltage


def test_delay_fault_delays_the_reply(port, zap_emulator):
    zap_emulator.faults.delay_s = 0.1
    assert exchange(port, ir.encode_echo(1)) == b""  # not within 50 ms
    time.sleep(0.1)
    assert port.read(7) == ir.encode_feedback(1, 0)
