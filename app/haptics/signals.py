"""Time signals for scripted operators: steps, ramps, sines, seeded band-limited noise, tables.

Each signal is a frozen value with `value(t) -> float`; `Channels` bundles six
of them into a wrench or pose offset. A table comes from a CSV file with a
header `t,fx,fy,fz,tx,ty,tz` (or any subset of the named columns).
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from app.errors import InputError

WRENCH_COLUMNS = ("fx", "fy", "fz", "tx", "ty", "tz")
POSE_COLUMNS = ("x", "y", "z", "roll", "pitch", "yaw")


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
    _f: tuple = field(init=False, repr=False, compare=False)  # angular frequencies [rad/s]
    _p: tuple = field(init=False, repr=False, compare=False)  # phases [rad]

    def __post_init__(self) -> None:
        rng = np.random.default_rng(self.seed)
        f = 2 * np.pi * rng.uniform(0.05, 1.0, self.components) * self.bandwidth
        p = rng.uniform(0, 2 * np.pi, self.components)
        object.__setattr__(self, "_f", tuple(f.tolist()))
        object.__setattr__(self, "_p", tuple(p.tolist()))

    def value(self, t: float) -> float:
        if t < self.t0:
            return 0.0
        fade = min(1.0, (t - self.t0) / self.ramp) if self.ramp > 0 else 1.0
        tau = t - self.t0
        total = sum(math.sin(f * tau + p) for f, p in zip(self._f, self._p))
        return fade * self.std * math.sqrt(2.0 / self.components) * total


@dataclass(frozen=True)
class Table:
    """Linear interpolation in (times, values); held at the ends."""

    times: tuple[float, ...]
    values: tuple[float, ...]

    def value(self, t: float) -> float:
        return float(np.interp(t, self.times, self.values))


@dataclass(frozen=True)
class Channels:
    """Six signals, one per axis."""

    signals: tuple = (Constant(),) * 6

    def value(self, t: float) -> np.ndarray:
        return np.array([s.value(t) for s in self.signals])


def read_csv_channels(path: str | Path, columns: tuple[str, ...] = WRENCH_COLUMNS) -> Channels:
    """Channels from a CSV file with a `t` column and any of `columns`; others are zero."""
    path = Path(path)
    try:
        with path.open(newline="") as fh:
            rows = list(csv.reader(fh))
    except OSError as exc:
        raise InputError(f"{path}: cannot read ({exc.strerror})") from None
    if not rows:
        raise InputError(f"{path}: empty file; expected a header t,{','.join(columns)}")
    header = [h.strip() for h in rows[0]]
    if "t" not in header:
        raise InputError(f"{path}: header has no 't' column (got {','.join(header)})")
    unknown = [h for h in header if h != "t" and h not in columns]
    if unknown:
        raise InputError(f"{path}: unknown column {unknown[0]!r}; expected t and any of "
                         f"{','.join(columns)}")
    data = []
    for n, row in enumerate(rows[1:], start=2):
        if not row:
            continue
        try:
            data.append([float(v) for v in row])
        except ValueError:
            raise InputError(f"{path}: line {n}: not a number in {row!r}") from None
        if len(row) != len(header):
            raise InputError(f"{path}: line {n}: expected {len(header)} values, got {len(row)}")
    if len(data) < 1:
        raise InputError(f"{path}: no data rows")
    arr = np.array(data)
    times = arr[:, header.index("t")]
    if np.any(np.diff(times) <= 0):
        raise InputError(f"{path}: column t must increase strictly")
    signals = []
    for name in columns:
        if name in header:
            signals.append(Table(tuple(times), tuple(arr[:, header.index(name)])))
        else:
            signals.append(Constant())
    return Channels(tuple(signals))
