"""IR Open Protocol packets: every worked packet of the protocol manual, byte for byte, from
the typed driver calls and from the encoders, and parsed back; the parsers on noise."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from drivers import ir_protocol as ir
from drivers.errors import DriverChecksumError, DriverProtocolError
from drivers.mightyzap import MightyZapBus


def h(text: str) -> bytes:
    return bytes.fromhex(text)


# (driver call on a bus in feedback mode 1, expected command bytes)
WRITES = [
    (lambda b: b.factory_reset(1, reset_id=True), "FF FF FF 01 03 F6 01 04"),
    (lambda b: b.restart(0), "FF FF FF 00 02 F8 05"),
    (lambda b: b.write_register(0, ir.ID, 1), "FF FF FF 00 04 F3 03 01 04"),
    (lambda b: b.set_goal_position(1, 2047), "FF FF FF 01 05 F3 86 FF 07 7A"),
    (lambda b: b.set_goal_speed(1, 512), "FF FF FF 01 05 F3 88 00 02 7C"),
    (lambda b: b.set_goal_current(1, 800), "FF FF FF 01 05 F3 8A 20 03 59"),
    (lambda b: b.write_register(1, ir.CURRENT_LIMIT, 800), "FF FF FF 01 05 F3 34 20 03 AF"),
    (lambda b: b.write_register(1, ir.SHORT_STROKE_LIMIT, 100), "FF FF FF 01 05 F3 06 64 00 9C"),
    (lambda b: b.set_force(1, False), "FF FF FF 01 04 F3 80 00 87"),
    (lambda b: b.set_force(0, False), "FF FF FF 00 04 F3 80 00 88"),
    (lambda b: b.configure_feedback_mode(1, 2), "FF FF FF 01 04 F3 10 02 F5"),
    (lambda b: b.write_register(0, ir.ALARM_SHUTDOWN, 0x20), "FF FF FF 00 04 F3 12 20 D6"),
    (lambda b: b.execute(1), "FF FF FF 01 02 F5 07"),
    (lambda b: b.sync_goal_positions({1: 1023, 2: 2047}),
     "FF FF FF FE 0A 73 86 02 01 FF 03 02 FF 07 F1"),
]

# (driver call, command bytes, reply bytes, value the call returns)
READS = [
    (lambda b: b.echo(0).error, "FF FF FF 00 02 F1 0C", "FF FF FF 00 02 00 FD", 0),
    (lambda b: b.present_position(0), "FF FF FF 00 04 F2 8C 02 7B",
     "FF FF FF 00 04 00 FF 07 F5", 2047),
    (lambda b: b.read_register(0, ir.PRESENT_OPERATING_RATE), "FF FF FF 00 04 F2 90 02 77",
     "FF FF FF 00 04 00 FF 03 F9", 1023),
    (lambda b: b.present_voltage(0), "FF FF FF 00 04 F2 92 01 76",
     "FF FF FF 00 03 00 7B 81", 12.3),
]


@pytest.mark.parametrize(("call", "expected"), WRITES)
def test_writes_produce_the_worked_packets(fake_port, call, expected):
    port = fake_port()
    call(MightyZapBus(port))
    assert port.written == [h(expected)]
    assert port.reads == 0  # feedback mode 1: stores, restart, reset are not answered
    ir.decode_frame(h(expected))  # and the packet parses back


@pytest.mark.parametrize(("call", "command", "reply", "value"), READS)
def test_reads_produce_the_worked_packets_and_parse_the_replies(fake_port, call, command,
                                                               reply, value):
    port = fake_port([h(reply)])
    assert call(MightyZapBus(port)) == pytest.approx(value)
    assert port.written == [h(command)]


def test_send_data_in_mode_2_reads_the_worked_reply(fake_port):
    port = fake_port([h("FF FF FF 01 02 00 FC")])
    bus = MightyZapBus(port, feedback_mode=ir.FEEDBACK_ALL)
    bus.send(1, ir.GOAL_POSITION.address, ir.u16(2047))
    assert port.written == [h("FF FF FF 01 05 F4 86 FF 07 79")]
    assert bus.status(1).error == 0


def test_factory_reset_reply_with_the_corrected_checksum_parses(fake_port):
    # The manual prints ...01 02 00 FD; the right checksum is FC.
    assert ir.decode_frame(h("FF FF FF 01 02 00 FC")) == ir.Frame(1, 0, b"")
    with pytest.raises(DriverChecksumError, match="ID 1"):
        ir.decode_frame(h("FF FF FF 01 02 00 FD"))


@pytest.mark.parametrize("text", [w[1] for w in WRITES] + [r[1] for r in READS]
                         + [r[2] for r in READS])
def test_every_worked_packet_round_trips_through_the_frame_codec(text):
    frame = ir.decode_frame(h(text))
    assert frame.encode() == h(text)


def test_symmetric_store_decodes_back():
    frame = ir.decode_frame(h("FF FF FF FE 0A 73 86 02 01 FF 03 02 FF 07 F1"))
    assert frame.device_id == ir.BROADCAST_ID and frame.code == ir.SYMMETRIC_STORE
    assert ir.decode_symmetric_store(frame.params) == (0x86, {1: ir.u16(1023), 2: ir.u16(2047)})


def test_parser_resyncs_across_garbage_split_packets_and_a_bad_checksum():
    good = h("FF FF FF 00 04 00 FF 07 F5")
    bad = h("FF FF FF 00 03 00 7B 80")
    stream = b"\x12\xff" + good + bad + b"\xff\xff" + good
    parser = ir.IrFrameParser()
    frames = []
    for i in range(0, len(stream), 3):
        frames += parser.feed(stream[i:i + 3])
    assert frames == [ir.Frame(0, 0, ir.u16(2047))] * 2
    assert parser.bad_frames >= 1


def test_decode_rejects_wrong_size():
    with pytest.raises(DriverProtocolError, match="SIZE"):
        ir.decode_frame(h("FF FF FF 00 05 00 FF 07 F5"))


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=64))
def test_decode_frame_raises_only_documented_errors(data):
    try:
        frame = ir.decode_frame(data)
    except (DriverProtocolError, DriverChecksumError):
        return
    assert frame.encode() == data


@settings(max_examples=300, deadline=None)
@given(st.lists(st.binary(max_size=40), max_size=8))
def test_stream_parser_never_crashes_and_yields_only_valid_frames(chunks):
    parser = ir.IrFrameParser()
    for chunk in chunks:
        for frame in parser.feed(chunk):
            assert ir.decode_frame(frame.encode()) == frame


@settings(max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 0xFE), max_size=30), st.integers(0, 253), st.binary(max_size=20))
def test_a_valid_packet_after_noise_is_found(noise, device_id, data):
    # Noise without a header byte cannot hide the packet that follows it.
    parser = ir.IrFrameParser()
    packet = ir.encode_feedback(device_id, 0, data)
    frames = parser.feed(bytes(noise)) + parser.feed(packet)
    assert frames == [ir.Frame(device_id, 0, data)]
