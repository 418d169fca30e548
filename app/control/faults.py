"""Actuator faults (thesis eq. 6-7) and the external disturbance f_d.

Per leg i (1..6 in files and messages, index 0..5 inside), while the fault is
active (start <= t < end):

    tau_i^f = (1 - rho_i(t)) tau_i + f_i(t),

rho_i the lost fraction of the control rate, clipped to [0, 1] (the thesis's
"haptic" rho_2 = 0.2 + 0.3 sin(pi t) dips to -0.1: read as 0), f_i a bias [N].
Each is a constant plus a sum of terms amplitude * sin|cos(omega t + phase).
Outside the active window tau passes unchanged.

A fault file (TOML; numbers only, no expressions are evaluated):

    name = "two legs"
    [[leg]]
    leg = 1                # 1..6
    start = 5.0            # [s]
    end = 15.0             # [s], optional (default: never ends)
    rho = { constant = 0.3, terms = [{ kind = "cos", amplitude = 0.2, omega = 3.14159 }] }
    bias = { constant = 0.0, terms = [{ kind = "sin", amplitude = 0.1, omega = 1.0, phase = 0.0 }] }

The disturbance f_d = 0.01 sin(t) on each generalized axis is a separate switch
(`Disturbance`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from app.core import faults as kernels
from sim.table import MAX_DURATION_S, Table, load_toml

N_LEGS = 6


@dataclass(frozen=True)
class Term:
    """amplitude * sin(omega t + phase) or amplitude * cos(omega t + phase)."""

    kind: str          # "sin" or "cos"
    amplitude: float   # [1 for rho, N for the bias]
    omega: float       # [rad/s]
    phase: float = 0.0  # [rad]


@dataclass(frozen=True)
class Signal:
    """constant + sum of terms, a function of time t [s] (evaluated by `app.core.faults`)."""

    constant: float = 0.0
    terms: tuple[Term, ...] = ()


def sin(amplitude: float, omega: float, phase: float = 0.0) -> Term:
    return Term("sin", amplitude, omega, phase)


def cos(amplitude: float, omega: float, phase: float = 0.0) -> Term:
    return Term("cos", amplitude, omega, phase)


@dataclass(frozen=True)
class LegFault:
    """Fault of one leg (1..6): rho and bias from `start` until `end` (None: forever) [s]."""

    leg: int
    rho: Signal = field(default_factory=Signal)
    bias: Signal = field(default_factory=Signal)
    start: float = 0.0
    end: float | None = None

    def active(self, t: float) -> bool:
        return t >= self.start and (self.end is None or t < self.end)


@dataclass(frozen=True)
class FaultState:
    """What the UI shows at time t: rho (6,) after clipping, bias (6,) [N], faulty legs."""

    t: float
    rho: np.ndarray
    bias: np.ndarray
    faulty: tuple[bool, ...]

    @property
    def faulty_legs(self) -> tuple[int, ...]:
        """Faulty legs numbered 1..6."""
        return tuple(i + 1 for i, f in enumerate(self.faulty) if f)


@dataclass(frozen=True)
class FaultSet:
    """Faults of up to six legs (one entry per leg)."""

    legs: tuple[LegFault, ...] = ()
    name: str = "none"
    # the kernel's tables (`_pack`), made once
    packed: tuple[np.ndarray, np.ndarray] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        seen = set()
        for f in self.legs:
            if not 1 <= f.leg <= N_LEGS:
                raise ValueError(f"fault leg must be 1..6, got {f.leg}")
            if f.leg in seen:
                raise ValueError(f"leg {f.leg} has two fault entries; merge them into one")
            seen.add(f.leg)
        object.__setattr__(self, "packed", _pack(self.legs))

    def state(self, t: float) -> FaultState:
        rho, bias, faulty = np.empty(N_LEGS), np.empty(N_LEGS), np.empty(N_LEGS)
        legs, terms = self.packed
        kernels.state(legs, terms, t, rho, bias, faulty)
        return FaultState(t, rho, bias, tuple(bool(f) for f in faulty))

    def apply(self, t: float, tau) -> np.ndarray:
        """Leg forces (6,) [N] the faulty actuators deliver for the commanded `tau` at time t."""
        rho, bias, faulty, out = (np.empty(N_LEGS) for _ in range(4))
        legs, terms = self.packed
        kernels.state(legs, terms, t, rho, bias, faulty)
        kernels.apply(rho, bias, faulty, np.asarray(tau, dtype=float), out)
        return out


def _pack(legs: tuple[LegFault, ...]) -> tuple[np.ndarray, np.ndarray]:
    """The kernel's tables (`app.core.faults`): one row per leg, one row per term."""
    rows, terms = [], []
    for row, f in enumerate(legs):
        rows.append([f.leg - 1, f.start, math.inf if f.end is None else f.end,
                     f.rho.constant, f.bias.constant])
        for channel, signal in ((kernels.RHO, f.rho), (kernels.BIAS, f.bias)):
            for term in signal.terms:
                kind = kernels.SIN if term.kind == "sin" else kernels.COS
                terms.append([row, channel, kind, term.amplitude, term.omega, term.phase])
    return (np.array(rows, dtype=float).reshape(-1, 5),
            np.array(terms, dtype=float).reshape(-1, 6))


NO_FAULTS = FaultSet()

FAULT_PRESETS: dict[str, FaultSet] = {
    # Sections 3.1-3.2: legs 1, 3, 5 from 5 s.
    "simulation": FaultSet((
        LegFault(1, Signal(0.3, (cos(0.2, math.pi),)), Signal(0.0, (sin(0.1, 1.0),)), 5.0),
        LegFault(3, Signal(0.2, (sin(0.2, 1.0),)), Signal(0.0, (cos(0.5, 2.0),)), 5.0),
        LegFault(5, Signal(0.2, (sin(0.1, 2.0),)), Signal(0.0, (cos(1.0, 0.5),)), 5.0),
    ), "simulation"),
    # Section 4.3.1: legs 2, 4, 6 from 10 s.
    "haptic": FaultSet((
        LegFault(2, Signal(0.2, (sin(0.3, math.pi),)), Signal(0.0, (cos(0.3, 0.5, 10.0),)), 10.0),
        LegFault(4, Signal(0.3, (cos(0.1, 3.0, 2.0),)), Signal(0.0, (sin(0.2, 3.0),)), 10.0),
        LegFault(6, Signal(0.25, (cos(0.2, 1.0, 7.0),)), Signal(0.0, (sin(1.0, 1.0, 5.0),)),
                 10.0),
    ), "haptic"),
    "none": NO_FAULTS,
}


@dataclass(frozen=True)
class Disturbance:
    """f_d = amplitude sin(omega t) on each of the six generalized-force axes (thesis eq. 8;
    docs/controllers.md, f_d).

    It enters the dynamics as F = M Xddot + V + G + f_d, so the environment pushes
    with -f_d. amplitude [N on x, y, z; N m per rad on the angles], omega [rad/s].
    """

    enabled: bool = True
    amplitude: float = 0.01
    omega: float = 1.0

    def generalized(self, t: float) -> np.ndarray:
        """f_d(t) (6,); zeros when switched off."""
        if not self.enabled:
            return np.zeros(6)
        return np.full(6, self.amplitude * math.sin(self.omega * t))


# -- fault files ---------------------------------------------------------------------------
# Physical ranges of a fault file's numbers: rho is a fraction (clipped to [0, 1] when
# applied; its terms may swing past), the bias a force no 34 N actuator can exceed 30x.
_LIMITS = {"rho": (10.0, ""), "bias": (1000.0, "N")}
MAX_OMEGA = 1000.0   # [rad/s]: beyond half the 1 kHz sampling rate nothing is left to see
MAX_PHASE = 1000.0   # [rad]


def _signal(parent: Table, key: str) -> Signal:
    if key not in parent:
        return Signal()
    t = parent.table(key)
    bound, unit = _LIMITS[key]
    constant = t.number("constant", 0.0, min=-bound, max=bound, unit=unit)
    terms = []
    for term in t.tables("terms"):
        kind = term.string("kind", choices=("sin", "cos"))
        terms.append(Term(kind, term.number("amplitude", min=-bound, max=bound, unit=unit),
                          term.number("omega", min=0.0, max=MAX_OMEGA, unit="rad/s"),
                          term.number("phase", 0.0, min=-MAX_PHASE, max=MAX_PHASE,
                                      unit="rad")))
        term.finish()
    t.finish()
    return Signal(constant, tuple(terms))


def parse_faults(table: Table) -> FaultSet:
    """A `FaultSet` from a parsed fault file (see the module docstring)."""
    name = table.string("name", "custom")
    entries = table.tables("leg")
    seen: dict[int, int] = {}
    legs = []
    for k, entry in enumerate(entries):
        leg = entry.integer("leg", min=1)
        if leg > N_LEGS:
            raise entry.error("leg", f"must be 1..{N_LEGS}, got {leg}")
        if leg in seen:
            raise entry.error("leg", f"leg {leg} is already given in entry {seen[leg] + 1}; "
                                     "merge the two into one [[leg]] table")
        seen[leg] = k
        # Name the leg, not the array index, in every later message.
        t = Table(entry.data, entry.source, f"leg {leg}: ")
        t._used.add("leg")  # noqa: SLF001 - read above
        start = t.number("start", 0.0, min=0.0, max=MAX_DURATION_S, unit="s")
        end = t.number("end", None, min=0.0, max=MAX_DURATION_S, unit="s")
        if end is not None and end <= start:
            raise t.error("end", f"must be after start = {start:g} s, got {end:g}")
        rho, bias = _signal(t, "rho"), _signal(t, "bias")
        t.finish()
        legs.append(LegFault(leg, rho, bias, start, end))
    table.finish()
    return FaultSet(tuple(sorted(legs, key=lambda f: f.leg)), name)


def load_faults(path: str | Path) -> FaultSet:
    """Read and validate a fault file; errors are `InputError`s naming file, leg and field."""
    return parse_faults(load_toml(path))


def resolve_faults(spec: str) -> FaultSet:
    """A preset name ("simulation", "haptic", "none") or the path of a fault file."""
    if spec in FAULT_PRESETS:
        return FAULT_PRESETS[spec]
    return load_faults(spec)
