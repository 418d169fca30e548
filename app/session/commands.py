"""The engine's commands: one frozen dataclass per command, sent as objects.

The UI process puts them on the engine process's queue
(`app.session.process.EngineProcess.send`), so each must pickle: frozen
dataclasses of plain values do. `app.session.process.dispatch` applies them by
type; anything else that arrives is refused with an `error: ...` event, never a
crash. Every command takes effect at the engine's next tick.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, TypeAlias


@dataclass(frozen=True)
class Start:
    """Run the session (from ready or paused)."""


@dataclass(frozen=True)
class Pause:
    """Hold the mission clock and the robot; the device stays live."""


@dataclass(frozen=True)
class Reset:
    """Device at rest at home (tared), world at the start, mission cleared: ready."""


@dataclass(frozen=True)
class EStop:
    """Device to its safe state (hold, then forces off), robot stopped; `reason` goes to
    the events and the safety log."""

    reason: str = "e-stop pressed"


@dataclass(frozen=True)
class SetController:
    """Swap the inner-loop controller: `name` a key of `app.control.controllers.DISPLAY_NAMES`,
    `preset` a key of `app.control.gains.GAIN_PRESETS` (None: keep the current gains)."""

    name: str
    preset: str | None = None


@dataclass(frozen=True)
class InjectFaults:
    """Apply the fault preset `preset` (a key of `app.control.faults.FAULT_PRESETS`) from now."""

    preset: str


@dataclass(frozen=True)
class ClearFaults:
    """No faults on any leg from now."""


@dataclass(frozen=True)
class SetLegFault:
    """Constant fault on leg 1..6 from now: lost effectiveness `rho` [0..1], bias [N]."""

    leg: int
    rho: float
    bias: float


@dataclass(frozen=True)
class SetFeedback:
    """Force feedback on or off; `gain` scales it (None: keep the current gain)."""

    enabled: bool
    gain: float | None = None


@dataclass(frozen=True)
class SetHandTarget:
    """The live hand grabs the handle towards `offset` (x, y[, z]) from home [m]."""

    offset: tuple[float, ...]


@dataclass(frozen=True)
class ReleaseHand:
    """The live hand lets go of the handle."""


@dataclass(frozen=True)
class UseLiveHand:
    """Drop a scenario's scripted operator: the UI's live hand drives from the next tick."""


@dataclass(frozen=True)
class SetWorld:
    """A new engine on the shipped world `name`, on the same device."""

    name: str


@dataclass(frozen=True)
class LoadScenario:
    """A new engine built from the scenario file at `path`, on the same device."""

    path: str


@dataclass(frozen=True)
class Quit:
    """Stop the engine process (after an `EStop`: the device is left safe)."""


Command: TypeAlias = (Start | Pause | Reset | EStop | SetController | InjectFaults | ClearFaults
           | SetLegFault | SetFeedback | SetHandTarget | ReleaseHand | UseLiveHand | SetWorld
           | LoadScenario | Quit)


class CommandSink(Protocol):
    """Whatever takes engine commands (the engine process's handle, a UI, a test's fake)."""

    def send(self, command: Command) -> None:
        """Queue `command` for the engine's next tick (dropped if the engine is not running)."""
