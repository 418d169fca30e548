"""MightyZap 12Lf driver: the IR Open Protocol on one RS-485 bus, over pyserial.

`MightyZapBus` sends the eight instructions (echo, load, store, send,
execute, symmetric store, restart, factory reset) and typed calls on top of
them. Packets come from `drivers.ir_protocol`; this module only does I/O.

Replies follow the Feedback Return Mode (register 0x10) of each actuator:
0 = only Echo answers, 1 (factory default) = Echo and Load, 2 = every command.
Broadcast (ID 254) and symmetric store never answer. The bus keeps the mode
it assumes per ID (`feedback_mode`, set by `configure_feedback_mode`) and
never waits for a reply the actuator will not send. A write to register 0x10
itself is never awaited: the manual does not say whether the old or the new
mode decides that reply, and a stale reply is discarded before the next
request anyway.

A request without its reply within `timeout_s` is sent again `retries`
times; then `DriverTimeout` (or `DriverChecksumError` if the bytes came but
were corrupt) names the port, the ID and the command. A reply whose error
byte has bits the manual does not define (only 0x01 voltage and 0x20
overload exist since firmware 2.0) is a `DriverProtocolError`: it is most
likely the request itself, read back from an echoing adapter.

Echo. Many USB-RS-485 adapters keep their receiver on while they transmit,
so every request comes back before its reply. `echo="on"` reads back each
packet sent and checks it byte for byte (a mismatch is a `DriverBusError`
naming the port); `"off"` expects no echo; `"auto"` detects it at open with
a broadcast echo, which no actuator answers: if the bytes come back
verbatim, the adapter echoes.

Timing. Before each packet the driver keeps the bus quiet for the
`BusProfile`'s gap: `write_gap_s` after a write-only packet, `read_gap_s`
after a reply (the manual recommends 5 ms and 10 ms).

`factory_reset` and `restart` forget what the driver assumed about the ID
(feedback mode back to the EEPROM default 1, the last error byte).
"""

from __future__ import annotations

import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from drivers import ir_protocol as ir
from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_TIMEOUT_S
from drivers.bus_timing import MANUAL_PROFILE, BusProfile
from drivers.errors import (
    DriverBusError,
    DriverChecksumError,
    DriverInputError,
    DriverProtocolError,
    DriverTimeout,
)
from drivers.ir_protocol import Register
from drivers.mightyzap_model import MAX_CURRENT_MA, MAX_POSITION, MAX_SPEED_RAW
from drivers.serial_port import SerialPort

ECHO_MODES = ("auto", "on", "off")


@dataclass(frozen=True)
class ActuatorStatus:
    """The error byte of a reply (firmware >= 2.0 bits)."""

    device_id: int
    error: int

    @property
    def voltage_error(self) -> bool:
        return bool(self.error & ir.ERR_VOLTAGE)

    @property
    def overload(self) -> bool:
        return bool(self.error & ir.ERR_OVERLOAD)


class MightyZapBus:
    """One RS-485 bus of MightyZap actuators.

    `port` is a device path (opened at `baud`) or an open `SerialPort`.
    `feedback_mode` is the mode assumed for IDs not configured here (1 out of
    the box). `echo` is "auto", "on" or "off"; `echo_on` says what is in force.
    """

    def __init__(self, port: str | SerialPort, baud: int = ACTUATOR_BAUD,
                 timeout_s: float = ACTUATOR_TIMEOUT_S,
                 retries: int = 1, feedback_mode: int = ir.FEEDBACK_LOAD_ONLY,
                 echo: str = "off", profile: BusProfile = MANUAL_PROFILE) -> None:
        if retries < 0:
            raise DriverInputError(f"retries {retries} must be >= 0")
        if echo not in ECHO_MODES:
            raise DriverInputError(f"echo {echo!r}: expected one of {', '.join(ECHO_MODES)}")
        _check_mode(feedback_mode)
        self.port = SerialPort(port, baud, timeout_s) if isinstance(port, str) else port
        self.timeout_s = timeout_s
        self.retries = retries
        self.profile = profile
        self.default_feedback_mode = feedback_mode
        self.feedback_mode: dict[int, int] = {}
        self.last_error: dict[int, int] = {}
        self._quiet_until = 0.0  # monotonic time before which nothing is sent
        self.lost_replies = 0    # attempts that got no reply (each retried or failed)
        self._owed_echo = b""    # a write-only packet whose echo has not come back yet
        self.echo_on = echo == "on"
        if echo == "auto":
            self.echo_on = self.detect_echo()

    def detect_echo(self) -> bool:
        """True if a broadcast echo (never answered) comes back verbatim: the adapter echoes."""
        packet = ir.encode_packet(ir.BROADCAST_ID, ir.ECHO)
        self._wait_quiet()
        self.port.discard_input()
        self.port.write(packet)
        deadline = time.monotonic() + self.timeout_s
        heard = b""
        while len(heard) < len(packet):
            chunk = self.port.read_until_deadline(len(packet) - len(heard), deadline)
            if not chunk:
                break
            heard += chunk
        self._quiet_for(self.profile.read_gap_s)
        return heard == packet

    # -- raw instructions ---------------------------------------------------------------
    def echo(self, device_id: int) -> ActuatorStatus:
        """Echo (ping): always answered, except on broadcast."""
        _check_unicast(device_id, "echo")
        frame = self._transact(device_id, ir.ECHO, ir.encode_echo(device_id), 0, "echo")
        return ActuatorStatus(device_id, frame.code)

    def load(self, device_id: int, address: int, length: int) -> bytes:
        """Load Data: `length` bytes from `address` (answered in modes 1 and 2)."""
        _check_unicast(device_id, "load")
        what = f"load 0x{address:02X} ({length} bytes)"
        if self._mode(device_id) == ir.FEEDBACK_ECHO_ONLY:
            raise DriverInputError(
                f"MightyZap ID {device_id}: {what} impossible in feedback mode 0")
        packet = ir.encode_load(device_id, address, length)
        return self._transact(device_id, ir.LOAD_DATA, packet, length, what).params

    def store(self, device_id: int, address: int, data: bytes) -> None:
        """Store Data (answered only in mode 2, never on broadcast)."""
        packet = ir.encode_store(device_id, address, data)
        what = f"store 0x{address:02X}"
        if address == ir.FEEDBACK_RETURN_MODE.address:
            self._write_only(packet)
        else:
            self._write(device_id, ir.STORE_DATA, packet, what)

    def send(self, device_id: int, address: int, data: bytes) -> None:
        """Send Data: stored now, applied at the next Execution."""
        self._write(device_id, ir.SEND_DATA, ir.encode_send(device_id, address, data),
                    f"send 0x{address:02X}")

    def execute(self, device_id: int = ir.BROADCAST_ID) -> None:
        """Execution of the pending Send Data (broadcast by default: all at once)."""
        self._write(device_id, ir.EXECUTION, ir.encode_execute(device_id), "execute")

    def symmetric_store(self, address: int, length: int, data: Mapping[int, bytes]) -> None:
        """Sync write of `length` bytes at `address` to every ID in `data`, one packet, no reply."""
        self._write_only(ir.encode_symmetric_store(address, length, dict(data)))

    def restart(self, device_id: int) -> None:
        """Reboot (clears an overload shutdown; RAM registers back to defaults)."""
        self._write(device_id, ir.RESTART, ir.encode_restart(device_id), "restart")
        # RAM back to power-on values, overload cleared: the cached error byte is stale.
        if device_id == ir.BROADCAST_ID:
            self.last_error.clear()
        else:
            self.last_error.pop(device_id, None)

    def factory_reset(self, device_id: int, reset_id: bool = False,
                      reset_baud: bool = False) -> None:
        """EEPROM back to factory values; the ID and baud only if asked."""
        option = (ir.RESET_ID if reset_id else 0) | (ir.RESET_BAUD if reset_baud else 0)
        self._write(device_id, ir.FACTORY_RESET, ir.encode_factory_reset(device_id, option),
                    "factory reset")
        # The EEPROM is at its defaults again: feedback mode 1, whatever this bus assumed
        # by default (a broadcast `configure_feedback_mode` changes that default).
        if device_id == ir.BROADCAST_ID:
            self.default_feedback_mode = ir.FEEDBACK_LOAD_ONLY
            self.feedback_mode.clear()
            self.last_error.clear()
            return
        self.last_error.pop(device_id, None)
        if reset_id:
            self.feedback_mode.pop(device_id, None)  # no actuator has that ID any more
            device_id = 0
        self.feedback_mode[device_id] = ir.FEEDBACK_LOAD_ONLY

    # -- registers ----------------------------------------------------------------------
    def read_register(self, device_id: int, reg: Register) -> int:
        return int.from_bytes(self.load(device_id, reg.address, reg.size), "little")

    def write_register(self, device_id: int, reg: Register, value: int) -> None:
        if not reg.writable:
            raise DriverInputError(
                f"MightyZap register {reg.name} (0x{reg.address:02X}) is read-only")
        self.store(device_id, reg.address, ir.register_bytes(reg, value))

    # -- typed calls ----------------------------------------------------------------------
    def ping(self, device_id: int) -> ActuatorStatus:
        return self.echo(device_id)

    def timed_ping(self, device_id: int) -> float:
        """Round trip [s] of one echo, request out to reply in (the gap before it excluded)."""
        self._wait_quiet()
        t0 = time.perf_counter()
        self.echo(device_id)
        return time.perf_counter() - t0

    def scan(self, ids: Iterable[int]) -> list[int]:
        """The IDs among `ids` that answer an echo (each absent one costs the timeout)."""
        found = []
        for device_id in ids:
            try:
                self.echo(device_id)
            except (DriverTimeout, DriverChecksumError):
                continue
            found.append(device_id)
        return found

    def present_position(self, device_id: int) -> int:
        """Rod position [counts 0..4095]."""
        return self.read_register(device_id, ir.PRESENT_POSITION)

    def present_positions(self, ids: Iterable[int]) -> list[int]:
        """Positions [counts] of several actuators, one load each."""
        return [self.present_position(i) for i in ids]

    def present_current(self, device_id: int) -> int:
        """Motor current [mA], ±15 %."""
        return self.read_register(device_id, ir.PRESENT_CURRENT)

    def present_voltage(self, device_id: int) -> float:
        """Supply voltage [V] (register in 0.1 V)."""
        return self.read_register(device_id, ir.PRESENT_VOLTAGE) / 10.0

    def is_moving(self, device_id: int) -> bool:
        return self.read_register(device_id, ir.MOVING) != 0

    def set_goal_position(self, device_id: int, counts: int) -> None:
        """Goal position [counts 0..4095]; also turns force back on."""
        self.write_register(device_id, ir.GOAL_POSITION, _bounded(counts, MAX_POSITION, "position"))

    def set_goal_speed(self, device_id: int, raw: int) -> None:
        """Goal speed [0..1023 of the no-load speed], volatile register 0x88."""
        self.write_register(device_id, ir.GOAL_SPEED, _bounded(raw, MAX_SPEED_RAW, "speed"))

    def set_goal_current(self, device_id: int, current_ma: int) -> None:
        """Goal current [mA 0..1600] (stall-force ceiling), volatile register 0x8A."""
        self.write_register(device_id, ir.GOAL_CURRENT,
                            _bounded(current_ma, MAX_CURRENT_MA, "current"))

    def set_force(self, device_id: int, on: bool) -> None:
        """Force (torque) on or off; off leaves the rod back-drivable, the bus alive."""
        self.write_register(device_id, ir.FORCE_ON_OFF, 1 if on else 0)

    def sync_goal_positions(self, counts: Mapping[int, int]) -> None:
        """Goal positions [counts] of several actuators in one symmetric store."""
        self._sync(ir.GOAL_POSITION, counts, MAX_POSITION, "position")

    def sync_goal_currents(self, currents_ma: Mapping[int, int]) -> None:
        """Goal currents [mA] of several actuators in one symmetric store."""
        self._sync(ir.GOAL_CURRENT, currents_ma, MAX_CURRENT_MA, "current")

    def configure_feedback_mode(self, device_id: int, mode: int) -> None:
        """Write Feedback Return Mode (EEPROM) and remember it for this ID."""
        _check_mode(mode)
        self.write_register(device_id, ir.FEEDBACK_RETURN_MODE, mode)
        if device_id == ir.BROADCAST_ID:
            self.default_feedback_mode = mode
            self.feedback_mode.clear()
        else:
            self.feedback_mode[device_id] = mode

    def status(self, device_id: int) -> ActuatorStatus | None:
        """Error byte of the last reply from `device_id`, if any."""
        error = self.last_error.get(device_id)
        return None if error is None else ActuatorStatus(device_id, error)

    def close(self) -> None:
        self.port.close()

    # -- I/O ------------------------------------------------------------------------------
    def _mode(self, device_id: int) -> int:
        return self.feedback_mode.get(device_id, self.default_feedback_mode)

    def _sync(self, reg: Register, values: Mapping[int, int], limit: int, what: str) -> None:
        data = {i: ir.register_bytes(reg, _bounded(v, limit, what)) for i, v in values.items()}
        self.symmetric_store(reg.address, reg.size, data)

    def _write(self, device_id: int, code: int, packet: bytes, what: str) -> None:
        if device_id == ir.BROADCAST_ID or self._mode(device_id) != ir.FEEDBACK_ALL:
            self._write_only(packet)
        else:
            self._transact(device_id, code, packet, 0, what)

    def _write_only(self, packet: bytes) -> None:
        self._wait_quiet()
        self._settle_echo()
        self._send(packet)
        self._quiet_for(self.profile.write_gap_s)

    def _read_back(self, n: int) -> bytes:
        deadline = time.monotonic() + self.timeout_s
        heard = b""
        while len(heard) < n:
            chunk = self.port.read_until_deadline(n - len(heard), deadline)
            if not chunk:
                break
            heard += chunk
        return heard

    def _settle_echo(self) -> None:
        """The late echo a write-only packet still owes, read before anything else is sent:
        late (a busy host) is fine, never (an adapter that does not echo) is a bus error."""
        owed, self._owed_echo = self._owed_echo, b""
        if owed:
            self._check_echo(owed, self._read_back(len(owed)))

    def _wait_quiet(self) -> None:
        wait = self._quiet_until - time.monotonic()
        if wait > 0:
            time.sleep(wait)

    def _quiet_for(self, gap_s: float) -> None:
        self._quiet_until = time.monotonic() + gap_s

    def _send(self, packet: bytes, retryable: bool = False) -> None:
        """Write a packet; with echo on, read it back and check it. A missing echo is a
        `DriverTimeout` if `retryable` (the request is sent again), else still owed."""
        self.port.write(packet)
        if not self.echo_on:
            return
        heard = self._read_back(len(packet))
        if not heard and retryable:
            raise DriverTimeout("no echo of the request")
        if not heard:
            self._owed_echo = packet  # write-only: checked before the next packet
            return
        self._check_echo(packet, heard)

    def _check_echo(self, packet: bytes, heard: bytes) -> None:
        if heard != packet:
            got = f"read back {heard.hex(' ')}" if heard else \
                f"nothing came back within {self.timeout_s * 1e3:.0f} ms"
            raise DriverBusError(
                f"MightyZap bus on {self.port.path}: echo mismatch: sent {packet.hex(' ')}, "
                f"{got} (a collision on the bus, or an adapter that does not echo: "
                "use --echo auto or off)")

    def _transact(self, device_id: int, code: int, packet: bytes, n_data: int,
                  what: str) -> ir.Frame:
        attempts = 1 + self.retries
        error: type[Exception] = DriverTimeout
        reason = ""
        gap = self.profile.read_gap_s if code in (ir.ECHO, ir.LOAD_DATA) else \
            self.profile.write_gap_s
        for _ in range(attempts):
            self._wait_quiet()
            self._settle_echo()
            self.port.discard_input()  # a late reply to an earlier request
            reason = f"no reply within {self.timeout_s * 1e3:.0f} ms"
            try:
                self._send(packet, retryable=True)
                frame = self._read_reply(device_id, n_data, what, packet)
            except DriverChecksumError as exc:
                error, reason = DriverChecksumError, f"corrupt reply ({exc})"
                continue
            except DriverTimeout as exc:  # no echo: like no reply
                frame, reason = None, f"{exc} within {self.timeout_s * 1e3:.0f} ms"
            finally:
                self._quiet_for(gap)
            if frame is None:
                self.lost_replies += 1
                error = DriverTimeout
                continue
            self.last_error[device_id] = frame.code
            return frame
        raise error(f"MightyZap ID {device_id} on {self.port.path}: {what}: {reason} "
                    f"({attempts} attempt{'s' if attempts > 1 else ''})")

    def _read_reply(self, device_id: int, n_data: int, what: str,
                    request: bytes) -> ir.Frame | None:
        want = ir.feedback_length(n_data)
        parser = ir.IrFrameParser()
        deadline = time.monotonic() + self.timeout_s
        received = 0
        while True:
            chunk = self.port.read_until_deadline(want, deadline)
            if not chunk:
                if parser.bad_frames:
                    raise DriverChecksumError(f"{parser.bad_frames} bad packet(s)")
                return None
            received += len(chunk)
            for frame in parser.feed(chunk):
                if frame.device_id != device_id:
                    continue  # a stale reply from another actuator
                if self.echo_on and frame.encode() == request:
                    continue  # the late echo of an earlier attempt of this request
                if frame.code & ~ir.ERR_DEFINED:
                    # An instruction code where the error byte belongs: a request read back.
                    hint = " (it reads as a request: the adapter echoes, use --echo on)" \
                        if frame.code in ir.COMMAND_NAMES else ""
                    raise DriverProtocolError(
                        f"MightyZap ID {device_id} on {self.port.path}: {what}: error byte "
                        f"0x{frame.code:02X} has bits the 12Lf does not define "
                        f"(only 0x01 voltage, 0x20 overload){hint}")
                if len(frame.params) != n_data:
                    raise DriverProtocolError(
                        f"MightyZap ID {device_id} on {self.port.path}: reply with "
                        f"{len(frame.params)} data bytes, expected {n_data}")
                return frame
            if parser.bad_frames and received >= want:
                raise DriverChecksumError(f"{parser.bad_frames} bad packet(s)")


def _check_unicast(device_id: int, what: str) -> None:
    if not 0 <= device_id <= ir.MAX_ID:
        raise DriverInputError(f"MightyZap {what} needs an ID 0..{ir.MAX_ID}, got {device_id}")


def _check_mode(mode: int) -> None:
    if mode not in (ir.FEEDBACK_ECHO_ONLY, ir.FEEDBACK_LOAD_ONLY, ir.FEEDBACK_ALL):
        raise DriverInputError(f"MightyZap feedback return mode {mode} is not 0, 1 or 2")


def _bounded(value: int, limit: int, what: str) -> int:
    value = int(value)
    if not 0 <= value <= limit:
        raise DriverInputError(f"MightyZap goal {what} {value} out of range 0..{limit}")
    return value
