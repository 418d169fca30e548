"""Scripted operators of a session: force profiles and replays (the pilot is in app.teleop).

- `profile`: a wrench time series pushing the handle (CSV or generated signals);
- `replay`: re-drives a recorded session's operator input, the hand's wrench of
  every tick (`operator.npz` written by `app.recording.operator_file`), so the same
  scenario and seed reproduce the run.
"""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np

from app.errors import InputError
from sim.world_sim import WorldSim

MIN_PERIOD_S, MAX_PERIOD_S = 1e-4, 0.1  # a recording's tick period [s]
MAX_REPLAY_WRENCH = 1e4                 # a recorded hand's force [N] or torque [N m]


def _check_period(file: Path, period: np.ndarray) -> float:
    if period.shape != () or period.dtype.kind not in "iuf":
        raise InputError(f"{file}: period: expected one number [s], got {period.dtype} "
                         f"array of shape {period.shape}")
    value = float(period)
    if not (math.isfinite(value) and MIN_PERIOD_S <= value <= MAX_PERIOD_S):
        raise InputError(f"{file}: period: must be in [{MIN_PERIOD_S:g}, {MAX_PERIOD_S:g}] s, "
                         f"got {value:g}")
    return value


def _check_wrenches(file: Path, wrenches: np.ndarray) -> np.ndarray:
    if wrenches.dtype.kind not in "iuf":
        raise InputError(f"{file}: hand_wrench: expected numbers, got {wrenches.dtype}")
    if wrenches.ndim != 2 or wrenches.shape[1] != 6 or len(wrenches) == 0:
        raise InputError(f"{file}: hand_wrench: must be (n, 6) with n >= 1 ticks, got shape "
                         f"{wrenches.shape}")
    bad = ~np.isfinite(wrenches) | (np.abs(wrenches) > MAX_REPLAY_WRENCH)
    if bad.any():
        k, axis = np.argwhere(bad)[0]
        raise InputError(f"{file}: hand_wrench: tick {k}, axis {axis}: must be finite and within "
                         f"+-{MAX_REPLAY_WRENCH:g} N or N m, got {wrenches[k, axis]:g}")
    return np.asarray(wrenches, float)


class ReplayOperator:
    """Applies the recorded hand wrench of tick k at tick k; nothing after the end
    (an `app.haptics.operators.Operator`)."""

    def __init__(self, wrenches: np.ndarray, period: float, source: str = "<replay>") -> None:
        self.wrenches = np.asarray(wrenches, float)
        self.period = period
        self.source = source

    @staticmethod
    def load(path: str | Path) -> ReplayOperator:
        """From a session directory (its operator.npz) or the .npz file itself."""
        path = Path(path)
        file = path / "operator.npz" if path.is_dir() else path
        try:
            data = np.load(file, allow_pickle=False)
            if not isinstance(data, np.lib.npyio.NpzFile):
                raise InputError(f"{file}: not an operator recording (one array; expected an "
                                 ".npz archive with hand_wrench and period)")
            with data:
                wrenches, period = data["hand_wrench"], data["period"]
        except InputError:
            raise
        except FileNotFoundError:
            raise InputError(f"{file}: no recorded operator input (run a session with "
                             "`haptic-teleop run ... --out DIR` first)") from None
        except KeyError as exc:
            raise InputError(f"{file}: not an operator recording: {exc.args[0]} (expected "
                             "arrays hand_wrench and period)") from None
        except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            raise InputError(f"{file}: not an operator recording ({reason})") from None
        return ReplayOperator(_check_wrenches(file, wrenches), _check_period(file, period),
                              str(file))

    def reset(self) -> None:
        pass   # indexed by loop time: a reset loop replays from the start

    def update(self, world: WorldSim) -> None:
        pass   # the recording decides, not the world

    def hand_target(self, t: float) -> np.ndarray | None:
        return None   # a recorded wrench, not a place

    def hand_wrench(self, t: float, handle_offset: np.ndarray,
                    handle_velocity: np.ndarray) -> np.ndarray | None:
        k = int(round(t / self.period))
        if k >= len(self.wrenches):
            return None
        return self.wrenches[k]
