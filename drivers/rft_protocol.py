"""Robotous RFT UART protocol: packet encoding and decoding, no I/O.

Command: 11 bytes `55 | D1..D8 | CHK | AA`; response: 19 bytes
`55 | D1..D16 | CHK | AA`; CHK = plain sum of the data bytes & 0xFF (SOP and
EOP excluded). D1 is the command / response ID. F/T values are big-endian
int16 divided by DF (force) and DT (torque). Facts from the RFT manual rev 1.82
as collected in docs/hardware.md §2.1-2.3.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from drivers.errors import DriverChecksumError, DriverInputError, DriverProtocolError

SOP = 0x55
EOP = 0xAA
COMMAND_LENGTH = 11
RESPONSE_LENGTH = 19

READ_MODEL_NAME = 0x01
READ_SERIAL_NUMBER = 0x02
READ_FIRMWARE_VERSION = 0x03
SET_COMM_ID = 0x04       # CAN / Ethernet only
READ_COMM_ID = 0x05      # CAN / Ethernet only
SET_BAUD = 0x06
READ_BAUD = 0x07
SET_FILTER = 0x08
READ_FILTER = 0x09
READ_FT_ONCE = 0x0A
START_FT_OUTPUT = 0x0B
STOP_FT_OUTPUT = 0x0C    # no response
SET_OUTPUT_RATE = 0x0F
READ_OUTPUT_RATE = 0x10
SET_BIAS = 0x11          # no response
READ_OVERLOAD_COUNT = 0x12

COMMAND_NAMES = {
    READ_MODEL_NAME: "read model name", READ_SERIAL_NUMBER: "read serial number",
    READ_FIRMWARE_VERSION: "read firmware version", SET_COMM_ID: "set comm ID",
    READ_COMM_ID: "read comm ID", SET_BAUD: "set baud rate", READ_BAUD: "read baud rate",
    SET_FILTER: "set filter", READ_FILTER: "read filter", READ_FT_ONCE: "read F/T once",
    START_FT_OUTPUT: "start F/T output", STOP_FT_OUTPUT: "stop F/T output",
    SET_OUTPUT_RATE: "set output rate", READ_OUTPUT_RATE: "read output rate",
    SET_BIAS: "set bias", READ_OVERLOAD_COUNT: "read overload count",
}

# Error codes of a failed setting (RM §3.6.19).
ERROR_CODES = {0: "no error", 1: "unsupported command", 2: "parameter out of range",
               3: "failed to set (EEPROM write error)"}

# Baud parameter -> bps; 0 and 4 are both 115200 (RM §3.6.7).
BAUD_PARAMS = {0: 115200, 1: 921600, 2: 460800, 3: 230400, 4: 115200, 5: 57600}
BAUD_TO_PARAM = {921600: 1, 460800: 2, 230400: 3, 115200: 0, 57600: 5}
# Output-rate parameter -> Hz (RM §3.6.14; 6 is 333 Hz, not RH12's "300").
RATE_PARAMS = {0: 200, 1: 10, 2: 20, 3: 50, 4: 100, 5: 200, 6: 333, 7: 500, 8: 1000}
RATE_TO_PARAM = {10: 1, 20: 2, 50: 3, 100: 4, 200: 0, 333: 6, 500: 7, 1000: 8}
# Highest output rate [Hz] each UART baud allows (RM p.19 table).
MAX_RATE_FOR_BAUD = {115200: 333, 921600: 1000, 460800: 500, 230400: 500, 57600: 200}
# First-order LPF parameter -> cutoff [Hz] (manual order; RH12's labels are reversed).
FILTER_CUTOFFS = {1: 500, 2: 300, 3: 200, 4: 150, 5: 100, 6: 50, 7: 40, 8: 30, 9: 20,
                  10: 10, 11: 5, 12: 3, 13: 2, 14: 1}
CUTOFF_TO_PARAM = {v: k for k, v in FILTER_CUTOFFS.items()}

# RFT80-6A01 dividers (RM p.17): counts per N and per N m.
RFT80_FORCE_DIVIDER = 50.0
RFT80_TORQUE_DIVIDER = 1000.0

AXES = ("fx", "fy", "fz", "tx", "ty", "tz")


@dataclass(frozen=True)
class Response:
    """A decoded 19-byte response: `response_id` = D1, `data` = D2..D16 (15 bytes)."""

    response_id: int
    data: bytes


@dataclass(frozen=True)
class FtSample:
    """One F/T reading: wrench [fx, fy, fz (N), tx, ty, tz (N m)] and overload per axis."""

    wrench: np.ndarray
    overload: tuple[bool, ...] = field(default=(False,) * 6)
    raw: tuple[int, ...] = (0,) * 6  # int16 counts as sent


def data_checksum(data: bytes) -> int:
    return sum(data) & 0xFF


def encode_command(command_id: int, params: bytes = b"") -> bytes:
    """An 11-byte command; the unused data bytes are sent as 0 like every known driver."""
    if len(params) > 7:
        raise DriverInputError(f"RFT command 0x{command_id:02X}: {len(params)} params (max 7)")
    data = bytes((command_id,)) + bytes(params) + bytes(7 - len(params))
    return bytes((SOP,)) + data + bytes((data_checksum(data), EOP))


def encode_response(response_id: int, data: bytes = b"") -> bytes:
    """A 19-byte response (what the sensor sends), data padded with zeros to 15 bytes."""
    if len(data) > 15:
        raise DriverInputError(f"RFT response 0x{response_id:02X}: {len(data)} data bytes (max 15)")
    body = bytes((response_id,)) + bytes(data) + bytes(15 - len(data))
    return bytes((SOP,)) + body + bytes((data_checksum(body), EOP))


def _decode(packet: bytes, length: int, kind: str) -> bytes:
    packet = bytes(packet)
    if len(packet) != length or packet[0] != SOP or packet[-1] != EOP:
        raise DriverProtocolError(f"not an RFT {kind} ({length} bytes, 55..AA): {packet.hex(' ')}")
    body = packet[1:-2]
    if data_checksum(body) != packet[-2]:
        raise DriverChecksumError(
            f"RFT {kind} 0x{body[0]:02X} has checksum 0x{packet[-2]:02X}, "
            f"expected 0x{data_checksum(body):02X}")
    return body


def decode_command(packet: bytes) -> tuple[int, bytes]:
    """(command ID, D2..D8) of an 11-byte command."""
    body = _decode(packet, COMMAND_LENGTH, "command")
    return body[0], body[1:]


def decode_response(packet: bytes) -> Response:
    body = _decode(packet, RESPONSE_LENGTH, "response")
    return Response(body[0], body[1:])


def encode_ft(raw: tuple[int, ...] | np.ndarray, overload_bits: int = 0) -> bytes:
    """D2..D14 of an F/T response: six big-endian int16 counts and the overload byte."""
    out = bytearray()
    for value in raw:
        out += int(value).to_bytes(2, "big", signed=True)
    out.append(overload_bits & 0x3F)
    return bytes(out)


def wrench_to_raw(wrench: np.ndarray, force_divider: float = RFT80_FORCE_DIVIDER,
                  torque_divider: float = RFT80_TORQUE_DIVIDER) -> tuple[int, ...]:
    """int16 counts of a wrench, rounded and saturated like a 16-bit sensor output."""
    scale = np.array([force_divider] * 3 + [torque_divider] * 3)
    counts = np.clip(np.round(np.asarray(wrench, dtype=float) * scale), -32768, 32767)
    return tuple(int(c) for c in counts)


def overload_bits(flags: tuple[bool, ...]) -> int:
    """Overload byte: bit5 = Fx ... bit0 = Tz."""
    return sum(1 << (5 - i) for i, f in enumerate(flags) if f)


def decode_ft(response: Response, force_divider: float = RFT80_FORCE_DIVIDER,
              torque_divider: float = RFT80_TORQUE_DIVIDER) -> FtSample:
    """Wrench and overload flags of a 0x0A / 0x0B response."""
    if response.response_id not in (READ_FT_ONCE, START_FT_OUTPUT):
        raise DriverProtocolError(f"RFT response 0x{response.response_id:02X} is not F/T data")
    d = response.data
    raw = tuple(int.from_bytes(d[2 * i:2 * i + 2], "big", signed=True) for i in range(6))
    scale = np.array([force_divider] * 3 + [torque_divider] * 3)
    flags = tuple(bool(d[12] & (1 << (5 - i))) for i in range(6))
    return FtSample(np.array(raw, dtype=float) / scale, flags, raw)


def decode_text(response: Response) -> str:
    """The 15 ASCII characters of a name / serial / firmware reply, padding stripped."""
    return response.data.decode("ascii", errors="replace").rstrip("\x00 ").strip()


class RftFrameParser:
    """Splits a byte stream into fixed-length frames, resyncing after a bad one.

    0x55 can occur inside the data, so after a bad checksum or end byte the
    search restarts one byte after the rejected start. `bad_frames` counts
    losses of sync (one per run of rejected bytes between good frames, so one
    corrupted frame counts once); `skipped_bytes` counts the bytes dropped.
    `feed` returns the valid frames' bodies (D1..D16 or D1..D8).
    """

    def __init__(self, length: int = RESPONSE_LENGTH) -> None:
        self.length = length
        self._buf = bytearray()
        self.bad_frames = 0
        self.skipped_bytes = 0
        self._in_sync = True

    def _skip(self, n: int) -> None:
        if n <= 0:
            return
        if self._in_sync:
            self.bad_frames += 1
            self._in_sync = False
        self.skipped_bytes += n
        del self._buf[:n]

    def feed(self, data: bytes) -> list[bytes]:
        self._buf += data
        bodies: list[bytes] = []
        while True:
            start = self._buf.find(SOP)
            self._skip(len(self._buf) if start < 0 else start)
            if len(self._buf) < self.length:
                return bodies
            packet = self._buf[:self.length]
            body = bytes(packet[1:-2])
            if packet[-1] == EOP and data_checksum(body) == packet[-2]:
                bodies.append(body)
                del self._buf[:self.length]
                self._in_sync = True
            else:
                self._skip(1)

    def clear(self) -> None:
        self._buf.clear()


def responses(bodies: list[bytes]) -> list[Response]:
    return [Response(b[0], b[1:]) for b in bodies]
