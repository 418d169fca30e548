"""A pyserial port with the drivers' error mapping, and a read counter for tests.

Opening a path that does not exist (or is not a serial device) is bad user
input, `DriverInputError`; any failure once open (unplugged adapter, closed
pty) is `DriverPortError`, naming the port. `reads` counts read calls, so tests
can check that a write-only command never waited for a reply.
"""

from __future__ import annotations

import contextlib
import os
import termios
import time

import serial

from drivers.bus_defaults import PORT_TIMEOUT_S
from drivers.errors import DriverInputError, DriverPortError

# pyserial raises TypeError from in_waiting and termios.error from a flush when the fd is gone.
_PORT_ERRORS = (serial.SerialException, OSError, TypeError, termios.error)


class SerialPort:
    """8N1, no flow control; reads return what arrived before the deadline."""

    def __init__(self, path: str, baud: int, timeout_s: float = PORT_TIMEOUT_S) -> None:
        if not isinstance(path, str) or not path:
            raise DriverInputError(f"serial port {path!r}: empty name")
        if baud <= 0:
            raise DriverInputError(f"serial port {path}: baud rate {baud} must be > 0")
        if not path.startswith(("socket://", "loop://", "rfc2217://")) and not os.path.exists(path):
            raise DriverInputError(f"serial port {path}: no such device")
        self.path = path
        self.baud = baud
        self.timeout_s = timeout_s
        self.reads = 0
        try:
            self._serial = serial.serial_for_url(
                path, baudrate=baud, bytesize=8, parity="N", stopbits=1,
                timeout=timeout_s, write_timeout=max(1.0, timeout_s), exclusive=True)
        except ValueError as exc:
            raise DriverInputError(f"serial port {path}: {exc}") from None
        except _PORT_ERRORS as exc:
            raise DriverInputError(f"serial port {path}: cannot open ({_reason(exc)})") from None

    def write(self, data: bytes) -> None:
        try:
            self._serial.write(data)
            self._serial.flush()
        except _PORT_ERRORS as exc:
            raise self._failed("write", exc) from None

    def read_available(self) -> bytes:
        """Whatever is buffered now, without waiting."""
        self.reads += 1
        try:
            n = self._serial.in_waiting
            return self._serial.read(n) if n else b""
        except _PORT_ERRORS as exc:
            raise self._failed("read", exc) from None

    def read_until_deadline(self, n: int, deadline: float) -> bytes:
        """Up to `n` bytes, returning early once `n` arrived or the deadline passed."""
        self.reads += 1
        remaining = deadline - time.monotonic()
        if remaining <= 0:
            return self.read_available()[:n] if n else b""
        try:
            self._serial.timeout = remaining
            return self._serial.read(n)
        except _PORT_ERRORS as exc:
            raise self._failed("read", exc) from None

    def discard_input(self) -> None:
        """Drop stale bytes (a late reply to an earlier, timed-out request)."""
        try:
            self._serial.reset_input_buffer()
        except _PORT_ERRORS as exc:
            raise self._failed("flush", exc) from None

    @property
    def is_open(self) -> bool:
        return self._serial.is_open

    def close(self) -> None:
        with contextlib.suppress(*_PORT_ERRORS):  # a vanished port
            self._serial.close()

    def _failed(self, what: str, exc: BaseException) -> DriverPortError:
        return DriverPortError(f"serial port {self.path}: {what} failed ({_reason(exc)})")


def _reason(exc: BaseException) -> str:
    text = getattr(exc, "strerror", None) or str(exc) or type(exc).__name__
    return text.splitlines()[0]
