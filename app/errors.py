"""Domain exceptions of the application.

`InputError` marks bad user input (a file, a key, a value): the CLI prints its
message as one line and exits with code 2. Messages name the file, the key and
what is wrong, so the user can fix it without reading a traceback.
"""

from __future__ import annotations


class HapticTeleopError(Exception):
    """Base of every error this application raises on purpose."""


class InputError(HapticTeleopError, ValueError):
    """Bad user input: a file, key or value that cannot be used as given."""


class DeviceError(HapticTeleopError):
    """The device (simulated or real) failed; the loop goes to its safe state."""


class Interrupted(HapticTeleopError):
    """SIGINT or SIGTERM stopped a command at session time `t` [s]; the CLI exits with
    128 + the signal number (130, 143) after the command kept what it had recorded."""

    def __init__(self, signum: int, t: float) -> None:
        import signal

        self.signum, self.t = signum, t
        self.exit_code = 128 + signum
        super().__init__(f"interrupted by {signal.Signals(signum).name} at {t:.1f} s")
