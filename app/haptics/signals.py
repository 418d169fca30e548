"""Time signals for scripted operators: steps, ramps, sines, seeded band-limited noise, tables.

Each signal is a frozen value with `value(t) -> float` (a `Signal`); `Channels`
bundles six of them into a wrench or pose offset. A table comes from a CSV file with a
header `t,fx,fy,fz,tx,ty,tz` (or any subset of the named columns).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

import numpy as np

from app.core.jit import kernel
from app.errors import InputError
from sim.table import MAX_DURATION_S, read_text

WRENCH_COLUMNS = ("fx", "fy", "fz", "tx", "ty", "tz")


class Signal(Protocol):
    """A scalar function of session time; deterministic, so a run can be replayed."""

    def value(self, t: float) -> float:
        """The signal at t [s], in the unit of its channel (N, N m, m or rad)."""


@dataclass(frozen=True)
class Constant:
    level: float = 0.0

    def value(self, t: float) -> float:
        return self.level


@dataclass(frozen=True)
class Step:
    """0 before t0, `amplitude` from t0 (until t1, when given) [unit of the channel]."""

    amplitude: float
    t0: float = 0.0
    t1: float = math.inf

    def value(self, t: float) -> float:
        return self.amplitude if self.t0 <= t < self.t1 else 0.0


@dataclass(frozen=True)
class Ramp:
    """Linear from 0 at t0 to `amplitude` at t1, held after."""

    amplitude: float
    t0: float
    t1: float

    def value(self, t: float) -> float:
        if t <= self.t0:
            return 0.0
        return self.amplitude * min(1.0, (t - self.t0) / (self.t1 - self.t0))


@dataclass(frozen=True)
class Sine:
    amplitude: float
    frequency: float  # [Hz]
    phase: float = 0.0  # [rad]
    t0: float = 0.0

    def value(self, t: float) -> float:
        if t < self.t0:
            return 0.0
        return self.amplitude * math.sin(2 * math.pi * self.frequency * (t - self.t0) + self.phase)


@dataclass(frozen=True)
class BandLimitedRandom:
    """Seeded smooth random signal: a sum of sines below `bandwidth` [Hz] with random phases,
    scaled so its standard deviation is `std` (peaks reach about 2.5 std).
    Deterministic in `seed` and evaluable at any t without state."""

    std: float
    bandwidth: float
    seed: int = 0
    components: int = 24
    t0: float = 0.0
    ramp: float = 1.0  # fade-in time [s], so the operator starts gently
    _f: np.ndarray = field(init=False, repr=False, compare=False)  # angular frequencies [rad/s]
    _p: np.ndarray = field(init=False, repr=False, compare=False)  # phases [rad]

    def __post_init__(self) -> None:
        rng = np.random.default_rng(self.seed)
        f = 2 * np.pi * rng.uniform(0.05, 1.0, self.components) * self.bandwidth
        p = rng.uniform(0, 2 * np.pi, self.components)
        object.__setattr__(self, "_f", f)
        object.__setattr__(self, "_p", p)

    def value(self, t: float) -> float:
        if t < self.t0:
            return 0.0
        fade = min(1.0, (t - self.t0) / self.ramp) if self.ramp > 0 else 1.0
        tau = t - self.t0
        return fade * self.std * math.sqrt(2.0 / self.components) * _sine_sum(self._f, self._p,
                                                                              tau)


@kernel
def _sine_sum(omega: np.ndarray, phase: np.ndarray, t: float) -> float:
    """sum_k sin(omega_k t + phase_k), compiled: an operator's hand runs at 1 kHz."""
    total = 0.0
    for k in range(omega.shape[0]):
        total += math.sin(omega[k] * t + phase[k])
    return total


class _Cursor:
    """Index of the last looked-up interval of a `Table`."""

    __slots__ = ("i",)

    def __init__(self) -> None:
        self.i = 0


@dataclass(frozen=True)
class Table:
    """Linear interpolation in (times, values); held at the ends.

    A session's clock moves forward: the lookup starts at the last interval and gallops
    ahead (1, 2, 4 ... rows, then a binary search in the last step), so a tick costs
    O(log d) for d rows passed since the last one, O(1) when the rows are at least a
    tick apart or a constant number of rows per tick; going back is a binary search."""

    times: tuple[float, ...]
    values: tuple[float, ...]
    _t: np.ndarray = field(init=False, repr=False, compare=False)
    _v: np.ndarray = field(init=False, repr=False, compare=False)
    _cursor: _Cursor = field(init=False, repr=False, compare=False, default_factory=_Cursor)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_t", np.asarray(self.times, float))
        object.__setattr__(self, "_v", np.asarray(self.values, float))

    def value(self, t: float) -> float:
        times, n = self._t, len(self._t)
        if t <= times[0]:
            return float(self._v[0])
        if t >= times[-1]:
            return float(self._v[-1])
        i = self._cursor.i
        if t < times[i]:
            i = int(np.searchsorted(times, t, side="right")) - 1
        elif t >= times[i + 1]:
            step = 1
            while i + step < n and times[i + step] <= t:
                i += step
                step *= 2
            hi = min(i + step, n - 1)
            i += int(np.searchsorted(times[i:hi + 1], t, side="right")) - 1
        self._cursor.i = i
        t0, t1 = times[i], times[i + 1]
        v0, v1 = self._v[i], self._v[i + 1]
        return float(v0 + (v1 - v0) * (t - t0) / (t1 - t0))


@dataclass(frozen=True)
class Channels:
    """Six signals, one per axis."""

    signals: tuple[Signal, ...] = (Constant(),) * 6
    _active: tuple[tuple[int, Signal], ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # Zero constants are skipped: most channels of an operator are idle.
        active = tuple((i, s) for i, s in enumerate(self.signals)
                       if not (isinstance(s, Constant) and s.level == 0.0))
        object.__setattr__(self, "_active", active)

    def value(self, t: float) -> np.ndarray:
        out = np.zeros(len(self.signals))
        for i, s in self._active:
            out[i] = s.value(t)
        return out


def read_csv_channels(path: str | Path, columns: tuple[str, ...] = WRENCH_COLUMNS,
                      max_abs: float = 1000.0, max_time: float = MAX_DURATION_S) -> Channels:
    """Channels from a UTF-8 CSV file with a `t` column [s] and any of `columns`; others are
    zero. Every value must be finite: t in [0, max_time] s, strictly increasing; the
    channels within +-max_abs (N or N m for a wrench)."""
    path = Path(path)
    rows = list(csv.reader(io.StringIO(read_text(path), newline="")))
    if not rows:
        raise InputError(f"{path}: empty file; expected a header t,{','.join(columns)}")
    header = [h.strip() for h in rows[0]]
    if "t" not in header:
        raise InputError(f"{path}: header has no 't' column (got {','.join(header)})")
    unknown = [h for h in header if h != "t" and h not in columns]
    if unknown:
        raise InputError(f"{path}: unknown column {unknown[0]!r}; expected t and any of "
                         f"{','.join(columns)}")
    if len(set(header)) != len(header):
        raise InputError(f"{path}: a column appears twice in the header {','.join(header)}")
    data = []
    for n, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        if len(row) != len(header):
            raise InputError(f"{path}: line {n}: expected {len(header)} values, got {len(row)}")
        data.append([_csv_number(path, n, name, v, max_time if name == "t" else max_abs,
                                 name == "t") for name, v in zip(header, row)])
    if len(data) < 1:
        raise InputError(f"{path}: no data rows")
    arr = np.array(data)
    times = arr[:, header.index("t")]
    bad = np.flatnonzero(np.diff(times) <= 0)
    if len(bad):
        raise InputError(f"{path}: line {bad[0] + 3}: column t must increase strictly "
                         f"({times[bad[0] + 1]:g} after {times[bad[0]]:g})")
    signals: list[Signal] = []
    for name in columns:
        if name in header:
            signals.append(Table(tuple(times.tolist()),
                                 tuple(arr[:, header.index(name)].tolist())))
        else:
            signals.append(Constant())
    return Channels(tuple(signals))


def _csv_number(path: Path, line: int, column: str, text: str, limit: float,
                is_time: bool) -> float:
    try:
        value = float(text)
    except ValueError:
        raise InputError(f"{path}: line {line}: column {column}: not a number: "
                         f"{text.strip()!r}") from None
    lo, unit = (0.0, "s") if is_time else (-limit, "N or N m")
    if not (math.isfinite(value) and lo <= value <= limit):
        raise InputError(f"{path}: line {line}: column {column}: must be a finite number in "
                         f"[{lo:g}, {limit:g}] {unit}, got {text.strip()}")
    return value
