"""Errors of the serial drivers (kept here: drivers/ never imports app/).

Every failure of a device or a port is a `DriverError` subclass whose message
names the port or the device ID and the command, so the hardware backend can
report it as the reason for going to its safe state. Bad user input (a port
that does not exist, a baud rate the device has no code for) is a
`DriverInputError`, which the CLI maps to exit code 2.
"""

from __future__ import annotations

from sim.errors import InputError


class DriverError(Exception):
    """A serial device failed: timeout, checksum, vanished port, bad reply."""


class DriverTimeout(DriverError):
    """No (complete) reply within the timeout, after every retry."""


class DriverChecksumError(DriverError):
    """A reply arrived whose checksum does not match its bytes."""


class DriverProtocolError(DriverError):
    """Bytes that are not a valid packet: bad header, size, ID or end byte."""


class DriverBusError(DriverError):
    """The bus itself misbehaves: an echoing adapter read back something other than what
    was sent (a collision, or an echo setting that does not match the adapter)."""


class DriverPortError(DriverError):
    """The serial port failed while open (unplugged, closed, I/O error)."""


class DriverStateError(DriverError):
    """A command the device does not accept in its current state (e.g. while streaming)."""


class DeviceRejected(DriverError):
    """The device answered that it could not do what was asked (result = failure)."""


class DriverInputError(InputError):
    """Bad user input to a driver (a port name, a baud rate): exit code 2 at the CLI."""
