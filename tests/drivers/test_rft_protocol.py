"""RFT UART packets: every worked packet of the RFT manual (checksums recomputed), byte for
byte, from the typed driver calls and the encoders, parsed back; the synthetic stream frame;
parsers on noise."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from drivers import rft_protocol as rp
from drivers.errors import DriverChecksumError, DriverProtocolError
from drivers.rft import RftSensor


def h(text: str) -> bytes:
    return bytes.fromhex(text)


def ok_reply(command_id: int) -> bytes:
    return rp.encode_response(command_id, bytes((1, 0)))


# (driver call, expected command, scripted reply)
COMMANDS = [
    (lambda s: s.read_model_name(), "55 01 00 00 00 00 00 00 00 01 AA",
     rp.encode_response(1, b"RFT80-6A01")),
    (lambda s: s.read_serial_number(), "55 02 00 00 00 00 00 00 00 02 AA",
     rp.encode_response(2, b"X")),
    (lambda s: s.read_firmware_version(), "55 03 00 00 00 00 00 00 00 03 AA",
     rp.encode_response(3, b"V")),
    (lambda s: s.set_baud(921600), "55 06 01 00 00 00 00 00 00 07 AA", ok_reply(6)),
    (lambda s: s.read_baud(), "55 07 00 00 00 00 00 00 00 07 AA", rp.encode_response(7, b"\0\0")),
    (lambda s: s.set_filter(100), "55 08 01 05 00 00 00 00 00 0E AA", ok_reply(8)),
    (lambda s: s.read_filter(), "55 09 00 00 00 00 00 00 00 09 AA", rp.encode_response(9)),
    (lambda s: s.read_once(), "55 0A 00 00 00 00 00 00 00 0A AA", rp.encode_response(0x0A)),
    (lambda s: s.start_streaming(), "55 0B 00 00 00 00 00 00 00 0B AA", None),
    (lambda s: s.stop_streaming(), "55 0C 00 00 00 00 00 00 00 0C AA", None),
    (lambda s: s.set_output_rate(1000), "55 0F 08 00 00 00 00 00 00 17 AA", ok_reply(0x0F)),
    (lambda s: s.read_output_rate(), "55 10 00 00 00 00 00 00 00 10 AA",
     rp.encode_response(0x10)),
    (lambda s: s.set_bias(True), "55 11 01 00 00 00 00 00 00 12 AA", None),
    (lambda s: s.set_bias(False), "55 11 00 00 00 00 00 00 00 11 AA", None),
    (lambda s: s.read_overload_count(), "55 12 00 00 00 00 00 00 00 12 AA",
     rp.encode_response(0x12)),
]

STREAM_FRAME = "55 0B 01 F4 FF 06 13 88 01 F4 FF 06 00 00 00 00 00 9A AA"


@pytest.mark.parametrize(("call", "expected", "reply"), COMMANDS)
def test_commands_produce_the_worked_packets(fake_port, call, expected, reply):
    port = fake_port([reply] if reply else [])
    call(RftSensor(port))
    assert port.written == [h(expected)]
    assert rp.decode_command(h(expected)) == (h(expected)[1], h(expected)[2:9])
    if reply is None:
        assert port.reads == 0  # start, stop and bias wait for nothing


def test_synthetic_stream_frame_is_encoded_and_decoded():
    wrench = np.array([10.0, -5.0, 100.0, 0.5, -0.25, 0.0])
    raw = rp.wrench_to_raw(wrench, 50, 1000)
    assert rp.encode_response(0x0B, rp.encode_ft(raw, 0)) == h(STREAM_FRAME)
    sample = rp.decode_ft(rp.decode_response(h(STREAM_FRAME)), 50, 1000)
    np.testing.assert_allclose(sample.wrench, wrench)
    assert sample.overload == (False,) * 6


def test_dividers_are_configurable():
    sample = rp.decode_ft(rp.decode_response(h(STREAM_FRAME)), 50, 2000)
    assert sample.wrench[3] == pytest.approx(0.25)  # the common C++ default reads half


def test_overload_bits_map_to_axes():
    data = rp.encode_ft((0,) * 6, rp.overload_bits((True, False, False, False, False, True)))
    assert data[12] == 0b100001
    sample = rp.decode_ft(rp.Response(0x0B, data))
    assert sample.overload == (True, False, False, False, False, True)


def test_text_replies_drop_space_and_nul_padding():
    assert rp.decode_text(rp.Response(1, b"RFT80-6A01\0\0\0\0\0")) == "RFT80-6A01"
    assert rp.decode_text(rp.Response(1, b"RFT80-6A01     ")) == "RFT80-6A01"


def test_bad_checksum_and_end_byte_are_reported():
    with pytest.raises(DriverChecksumError, match="0x0B"):
        rp.decode_response(h(STREAM_FRAME[:-5] + "9B AA"))
    with pytest.raises(DriverProtocolError):
        rp.decode_response(h(STREAM_FRAME[:-2] + "AB"))


def test_stream_parser_skips_a_corrupt_frame_once_and_keeps_going():
    good = h(STREAM_FRAME)
    bad = good[:-2] + b"\x00" + good[-1:]
    parser = rp.RftFrameParser()
    bodies = []
    stream = good + bad + good + good
    for i in range(0, len(stream), 7):
        bodies += parser.feed(stream[i:i + 7])
    assert len(bodies) == 3
    assert parser.bad_frames == 1


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=60))
def test_decoders_raise_only_documented_errors(data):
    for decode in (rp.decode_response, rp.decode_command):
        with contextlib.suppress(DriverProtocolError, DriverChecksumError):
            decode(data)
    with contextlib.suppress(DriverProtocolError):
        rp.decode_ft(rp.Response(0x0B, data[:15].ljust(15, b"\0")))


@settings(max_examples=300, deadline=None)
@given(st.lists(st.binary(max_size=40), max_size=8))
def test_stream_parser_never_crashes_and_yields_only_valid_frames(chunks):
    parser = rp.RftFrameParser()
    for chunk in chunks:
        for body in parser.feed(chunk):
            assert len(body) == 16
            rp.decode_response(bytes((rp.SOP,)) + body + bytes((sum(body) & 0xFF, rp.EOP)))


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 255).filter(lambda b: b != rp.SOP), max_size=40),
       st.binary(min_size=13, max_size=13))
def test_a_frame_after_noise_is_found(noise, ft):
    parser = rp.RftFrameParser()
    frame = rp.encode_response(0x0B, ft)
    bodies = parser.feed(bytes(noise)) + parser.feed(frame)
    assert bodies == [frame[1:-2]]
