"""The RFT80 emulator's bytes: idle at power-up, commands ignored while streaming,
unsupported commands answered with error 1, stream at the output rate."""

from __future__ import annotations

import pytest
import serial

from drivers import rft_protocol as rp


@pytest.fixture
def port(rft_emulator):
    with serial.Serial(rft_emulator.path, 115200, timeout=0.05) as s:
        yield s


def test_idle_at_power_up(port):
    assert port.read(19) == b""


def test_only_stop_and_bias_while_streaming(port, rft_emulator):
    port.write(rp.encode_command(rp.START_FT_OUTPUT))
    assert rp.decode_response(port.read(19)).response_id == rp.START_FT_OUTPUT
    port.write(rp.encode_command(rp.READ_MODEL_NAME))
    port.timeout = 0.2
    ids = {b[0] for b in rp.RftFrameParser().feed(port.read(19 * 20))}
    assert ids == {rp.START_FT_OUTPUT}  # the model-name request was ignored
    port.write(rp.encode_command(rp.STOP_FT_OUTPUT))
    port.timeout = 0.05
    while port.read(19):
        pass  # frames in flight
    assert rft_emulator.streaming is False


def test_can_only_commands_answer_unsupported(port):
    port.write(rp.encode_command(rp.SET_COMM_ID, bytes((1, 2, 3))))
    assert rp.decode_response(port.read(19)).data[:2] == bytes((0, 1))


def test_bad_checksum_gets_no_answer(port):
    packet = bytearray(rp.encode_command(rp.READ_MODEL_NAME))
    packet[9] ^= 0xFF
    port.write(packet)
    assert port.read(19) == b""
