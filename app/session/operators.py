"""Scripted operators of a session: force profiles and replays (the pilot is in app.teleop).

- `profile`: a wrench time series pushing the handle (CSV or generated signals);
- `replay`: re-drives a recorded session's operator input, the hand's wrench of
  every tick (`operator.npz` written by `app.session.recording`), so the same
  scenario and seed reproduce the run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from app.errors import InputError


class ReplayOperator:
    """Applies the recorded hand wrench of tick k at tick k; nothing after the end."""

    def __init__(self, wrenches: np.ndarray, period: float, source: str = "<replay>") -> None:
        self.wrenches = np.asarray(wrenches, float)
        self.period = period
        self.source = source
        self.last_target = None

    @staticmethod
    def load(path: str | Path) -> ReplayOperator:
        """From a session directory (its operator.npz) or the .npz file itself."""
        path = Path(path)
        file = path / "operator.npz" if path.is_dir() else path
        try:
            with np.load(file) as data:
                wrenches, period = data["hand_wrench"], float(data["period"])
        except FileNotFoundError:
            raise InputError(f"{file}: no recorded operator input (run a session with "
                             "`haptic-teleop run ... --out DIR` first)") from None
        except (OSError, KeyError, ValueError) as exc:
            raise InputError(f"{file}: not an operator recording ({exc})") from None
        if wrenches.ndim != 2 or wrenches.shape[1] != 6:
            raise InputError(f"{file}: hand_wrench must be (n, 6), got {wrenches.shape}")
        return ReplayOperator(wrenches, period, str(file))

    def reset(self) -> None:
        pass

    def hand_wrench(self, t: float, handle_offset, handle_velocity) -> np.ndarray | None:
        k = int(round(t / self.period))
        if k >= len(self.wrenches):
            return None
        return self.wrenches[k]
