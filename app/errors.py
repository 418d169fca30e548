"""Domain exceptions of the application.

`InputError` (bad user input, exit code 2) is defined in `sim.errors`, the lowest
layer, so the TOML reader and the world files in `sim/` raise the same class the
application catches; it is imported here so the application has one errors module.
"""

from __future__ import annotations

from sim.errors import InputError

__all__ = ["DeviceError", "HapticTeleopError", "InputError", "Interrupted"]


class HapticTeleopError(Exception):
    """Base of every error this application raises on purpose."""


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
