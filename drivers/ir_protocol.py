"""MightyZap IR Open Protocol: packet encoding and decoding, no I/O.

A packet (both directions) is `FF FF FF | ID | SIZE | X | params | CHK` where
SIZE counts the bytes after itself (X + params + CHK = N + 2) and
`CHK = ~(ID + SIZE + X + sum(params)) & 0xFF`. For a command X is the
instruction code; for a feedback packet X is the error byte and the params
are the data read (16-bit values low byte first). Facts from the 12Lf manual
(EM-P, EM-M) as collected in docs/hardware.md §1.2-1.4.

The framing is the same both ways, so `IrFrameParser` serves the driver
(reading feedback) and the emulator (reading commands).
"""

from __future__ import annotations

from dataclasses import dataclass

from drivers.errors import DriverChecksumError, DriverInputError, DriverProtocolError

HEADER = b"\xff\xff\xff"
BROADCAST_ID = 0xFE
MAX_ID = 253
MIN_SIZE = 2  # X + CHK, no params

# Instruction codes (EM-P §2).
ECHO = 0xF1
LOAD_DATA = 0xF2
STORE_DATA = 0xF3
SEND_DATA = 0xF4
EXECUTION = 0xF5
FACTORY_RESET = 0xF6
RESTART = 0xF8
SYMMETRIC_STORE = 0x73

COMMAND_NAMES = {
    ECHO: "echo", LOAD_DATA: "load", STORE_DATA: "store", SEND_DATA: "send",
    EXECUTION: "execute", FACTORY_RESET: "factory reset", RESTART: "restart",
    SYMMETRIC_STORE: "symmetric store",
}

# Factory-reset option bits (EM-P §2.2): 1 = reset that item, 0 = keep it.
RESET_ID = 0x01
RESET_BAUD = 0x02

# Error byte bits, firmware >= 2.0 (EM-M §1.4.5); every other bit is "NONE".
ERR_VOLTAGE = 0x01
ERR_OVERLOAD = 0x20
ERR_DEFINED = ERR_VOLTAGE | ERR_OVERLOAD

# Feedback Return Mode values (register 0x10, EM-M §4.4.9).
FEEDBACK_ECHO_ONLY = 0
FEEDBACK_LOAD_ONLY = 1  # factory default
FEEDBACK_ALL = 2


@dataclass(frozen=True)
class Register:
    """One entry of the 12Lf control table: address, size [bytes], name, writable."""

    address: int
    size: int
    name: str
    writable: bool = True


# Control table (EM-M §4.3.1). Addresses < 0x80 are EEPROM, >= 0x80 RAM.
MODEL_NUMBER = Register(0x00, 2, "model number", writable=False)
FIRMWARE_VERSION = Register(0x02, 1, "firmware version", writable=False)
ID = Register(0x03, 1, "ID")
BAUD_RATE = Register(0x04, 1, "baud rate")
SHORT_STROKE_LIMIT = Register(0x06, 2, "short stroke limit")
LONG_STROKE_LIMIT = Register(0x08, 2, "long stroke limit")
PROTOCOL_TYPE = Register(0x0A, 1, "protocol type")
LOWEST_LIMIT_VOLTAGE = Register(0x0C, 1, "lowest limit voltage", writable=False)
HIGHEST_LIMIT_VOLTAGE = Register(0x0D, 1, "highest limit voltage", writable=False)
MOTOR_OPERATING_RATE = Register(0x0E, 2, "motor operating rate")
FEEDBACK_RETURN_MODE = Register(0x10, 1, "feedback return mode")
ALARM_LED = Register(0x11, 1, "alarm LED")
ALARM_SHUTDOWN = Register(0x12, 1, "alarm shutdown")
START_COMPLIANCE_MARGIN = Register(0x13, 1, "start compliance margin")
END_COMPLIANCE_MARGIN = Register(0x14, 1, "end compliance margin")
SPEED_LIMIT = Register(0x15, 2, "speed limit")
CALIBRATION_SHORT_STROKE = Register(0x18, 2, "calibration short stroke", writable=False)
CALIBRATION_LONG_STROKE = Register(0x1A, 2, "calibration long stroke", writable=False)
ACCELERATION_RATIO = Register(0x21, 1, "acceleration ratio")
DECELERATION_RATIO = Register(0x22, 1, "deceleration ratio")
MIN_POSITION_CALIBRATION = Register(0x2E, 1, "min position calibration")
MAX_POSITION_CALIBRATION = Register(0x2F, 1, "max position calibration")
CURRENT_LIMIT = Register(0x34, 2, "current limit")
FORCE_ON_OFF = Register(0x80, 1, "force on/off")
LED = Register(0x81, 1, "LED")
GOAL_POSITION = Register(0x86, 2, "goal position")
GOAL_SPEED = Register(0x88, 2, "goal speed")
GOAL_CURRENT = Register(0x8A, 2, "goal current")
PRESENT_POSITION = Register(0x8C, 2, "present position", writable=False)
PRESENT_CURRENT = Register(0x8E, 2, "present current", writable=False)
PRESENT_OPERATING_RATE = Register(0x90, 2, "present motor operating rate", writable=False)
PRESENT_VOLTAGE = Register(0x92, 1, "present voltage", writable=False)
MOVING = Register(0x96, 1, "moving", writable=False)

REGISTERS = {r.address: r for r in (
    MODEL_NUMBER, FIRMWARE_VERSION, ID, BAUD_RATE, SHORT_STROKE_LIMIT, LONG_STROKE_LIMIT,
    PROTOCOL_TYPE, LOWEST_LIMIT_VOLTAGE, HIGHEST_LIMIT_VOLTAGE, MOTOR_OPERATING_RATE,
    FEEDBACK_RETURN_MODE, ALARM_LED, ALARM_SHUTDOWN, START_COMPLIANCE_MARGIN,
    END_COMPLIANCE_MARGIN, SPEED_LIMIT, CALIBRATION_SHORT_STROKE, CALIBRATION_LONG_STROKE,
    ACCELERATION_RATIO, DECELERATION_RATIO, MIN_POSITION_CALIBRATION,
    MAX_POSITION_CALIBRATION, CURRENT_LIMIT, FORCE_ON_OFF, LED, GOAL_POSITION, GOAL_SPEED,
    GOAL_CURRENT, PRESENT_POSITION, PRESENT_CURRENT, PRESENT_OPERATING_RATE,
    PRESENT_VOLTAGE, MOVING)}

# Baud Rate register codes (EM-M §4.4.4); 38400 needs firmware > 1.5.
BAUD_CODES = {115200: 0x10, 57600: 0x20, 38400: 0x30, 19200: 0x40, 9600: 0x80}


@dataclass(frozen=True)
class Frame:
    """One decoded packet: command (`code` = instruction) or feedback (`code` = error byte)."""

    device_id: int
    code: int
    params: bytes = b""

    def encode(self) -> bytes:
        return encode_packet(self.device_id, self.code, self.params)


def checksum(body: bytes) -> int:
    """`~sum & 0xFF` over ID, SIZE, X and params."""
    return 0xFF - (sum(body) & 0xFF)


def encode_packet(device_id: int, code: int, params: bytes = b"") -> bytes:
    """The full packet for ID, instruction (or error byte) and params."""
    if not 0 <= device_id <= BROADCAST_ID:
        raise DriverInputError(f"MightyZap ID {device_id} out of range 0..{BROADCAST_ID}")
    if len(params) > 253:
        raise DriverInputError(f"MightyZap packet with {len(params)} params (max 253)")
    body = bytes((device_id, len(params) + 2, code)) + bytes(params)
    return HEADER + body + bytes((checksum(body),))


def decode_frame(packet: bytes) -> Frame:
    """Parse exactly one packet; raises `DriverProtocolError` or `DriverChecksumError`."""
    packet = bytes(packet)
    if len(packet) < 7 or packet[:3] != HEADER:
        raise DriverProtocolError(f"not an IR packet: {packet.hex(' ')}")
    size = packet[4]
    if size < MIN_SIZE or len(packet) != size + 5:
        raise DriverProtocolError(
            f"IR packet SIZE {size} does not match its {len(packet)} bytes: {packet.hex(' ')}")
    if packet[3] > BROADCAST_ID:
        raise DriverProtocolError(f"IR packet with ID 0x{packet[3]:02X}: {packet.hex(' ')}")
    if checksum(packet[3:-1]) != packet[-1]:
        raise DriverChecksumError(
            f"IR packet from ID {packet[3]} has checksum 0x{packet[-1]:02X}, "
            f"expected 0x{checksum(packet[3:-1]):02X}")
    return Frame(packet[3], packet[5], packet[6:-1])


class IrFrameParser:
    """Splits a byte stream into packets, resyncing on garbage and bad checksums.

    `feed(data)` returns the complete valid frames found so far; `bad_frames`
    counts packets dropped for a bad checksum or an impossible ID/SIZE.
    """

    def __init__(self) -> None:
        self._buf = bytearray()
        self.bad_frames = 0

    def feed(self, data: bytes) -> list[Frame]:
        self._buf += data
        frames: list[Frame] = []
        while True:
            start = self._buf.find(HEADER)
            if start < 0:
                # Keep a trailing partial header; drop the rest.
                keep = len(self._buf) - len(self._buf.rstrip(b"\xff"))
                del self._buf[:len(self._buf) - min(keep, 2)]
                return frames
            del self._buf[:start]
            # Runs of more than three 0xFF: the header ends at the last one before the ID.
            while len(self._buf) > 3 and self._buf[3] == 0xFF:
                del self._buf[0]
            if len(self._buf) < 5:
                return frames
            size = self._buf[4]
            if size < MIN_SIZE:
                self.bad_frames += 1
                del self._buf[:1]
                continue
            if len(self._buf) < size + 5:
                # A false header in stray bytes claims more than has come: if a complete
                # valid packet starts later in the buffer, the claim was false.
                later = self._valid_packet_after_start()
                if later < 0:
                    return frames
                self.bad_frames += 1
                del self._buf[:later]
                continue
            packet = bytes(self._buf[:size + 5])
            try:
                frames.append(decode_frame(packet))
            except (DriverChecksumError, DriverProtocolError):
                self.bad_frames += 1
                del self._buf[:1]  # resync: the real start may be inside this packet
                continue
            del self._buf[:size + 5]

    def _valid_packet_after_start(self) -> int:
        """Offset of the first later header that begins a complete valid packet, or -1."""
        start = self._buf.find(HEADER, 1)
        while start >= 0:
            if len(self._buf) >= start + 5:
                end = start + self._buf[start + 4] + 5
                if self._buf[start + 3] != 0xFF and end <= len(self._buf):
                    try:
                        decode_frame(bytes(self._buf[start:end]))
                        return start
                    except (DriverChecksumError, DriverProtocolError):
                        pass
            start = self._buf.find(HEADER, start + 1)
        return -1

    def clear(self) -> None:
        self._buf.clear()


def u16(value: int) -> bytes:
    """A 16-bit register value, low byte first."""
    return bytes((value & 0xFF, (value >> 8) & 0xFF))


def register_bytes(reg: Register, value: int) -> bytes:
    """`value` as the register's bytes; out of range is a `DriverInputError`."""
    limit = 1 << (8 * reg.size)
    if not 0 <= value < limit:
        raise DriverInputError(f"{reg.name} value {value} out of range 0..{limit - 1}")
    return value.to_bytes(reg.size, "little")


def encode_echo(device_id: int) -> bytes:
    return encode_packet(device_id, ECHO)


def encode_load(device_id: int, address: int, length: int) -> bytes:
    return encode_packet(device_id, LOAD_DATA, bytes((address, length)))


def encode_store(device_id: int, address: int, data: bytes) -> bytes:
    return encode_packet(device_id, STORE_DATA, bytes((address,)) + bytes(data))


def encode_send(device_id: int, address: int, data: bytes) -> bytes:
    return encode_packet(device_id, SEND_DATA, bytes((address,)) + bytes(data))


def encode_execute(device_id: int) -> bytes:
    return encode_packet(device_id, EXECUTION)


def encode_restart(device_id: int) -> bytes:
    return encode_packet(device_id, RESTART)


def encode_factory_reset(device_id: int, option: int) -> bytes:
    return encode_packet(device_id, FACTORY_RESET, bytes((option & 0x03,)))


def encode_symmetric_store(address: int, length: int, data: dict[int, bytes]) -> bytes:
    """Sync write to broadcast: addr, L, then per device ID and L bytes (never answered)."""
    params = bytearray((address, length))
    for device_id, chunk in data.items():
        if len(chunk) != length:
            raise DriverInputError(
                f"symmetric store of {length} bytes got {len(chunk)} for ID {device_id}")
        if not 0 <= device_id <= MAX_ID:
            raise DriverInputError(f"MightyZap ID {device_id} out of range 0..{MAX_ID}")
        params.append(device_id)
        params += chunk
    return encode_packet(BROADCAST_ID, SYMMETRIC_STORE, bytes(params))


def encode_feedback(device_id: int, error: int, data: bytes = b"") -> bytes:
    """A feedback packet (what an actuator sends back)."""
    return encode_packet(device_id, error, data)


def feedback_length(n_data: int) -> int:
    """Bytes of a feedback packet carrying `n_data` data bytes."""
    return n_data + 7


def decode_symmetric_store(params: bytes) -> tuple[int, dict[int, bytes]]:
    """(address, {ID: bytes}) of a symmetric-store command's params."""
    if len(params) < 2 or params[1] == 0 or (len(params) - 2) % (params[1] + 1):
        raise DriverProtocolError(f"malformed symmetric store params: {bytes(params).hex(' ')}")
    address, length = params[0], params[1]
    out = {}
    for i in range(2, len(params), length + 1):
        out[params[i]] = bytes(params[i + 1:i + 1 + length])
    return address, out
