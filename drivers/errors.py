"""Errors of the serial drivers (kept here: drivers/ never imports app/)."""

from __future__ import annotations


class DriverError(Exception):
    """A serial device failed: timeout, checksum, vanished port, bad reply."""


class DriverInputError(ValueError):
    """Bad user input to a driver (a port name, a baud rate): exit code 2 at the CLI."""
