"""Controller and observer gains: the thesis's presets and user overrides.

Presets (values in docs/reproduce.md, Gain presets):

- `simulation`: Tables 1 and 3 (k1 = 5, k2 = 2000, mu = 0.005);
- `experiment`: Tables 5 and 7, also the haptic device (k1 = 0.1, k2 = 400, mu = 0.09);
- `experiment-adjusted`: the same with mu = 0.01 (and so a 10 ms NFTSMC velocity
  filter), which runs on our force-controlled plant where mu = 0.09 does not.

NFTSMC has no observer; its velocity is a filtered difference whose time
constant `velocity_tau` defaults to mu / eso2_alpha1 and so follows a mu override
unless it is set itself.

The outside baselines (app/control/baselines.py) share the preset. Their gains
were chosen to match the linear part of the thesis's controller near e = 0, so
the comparison isolates what the sliding mode and the observer add:
computed-torque Kp = k2 (2000, 400) and Kd = k2 lambda2 + (q/p)/lambda2 (85 -> 90,
53). Super-twisting: k2 = 1.1 L and k1 = 1.5 sqrt(L) = 58 (the usual rule for a
disturbance rate |d/dt x3| <= L) with L = 1500 rad/s^3, the 99th percentile of the
true x3's rate on roll and pitch after the `simulation` faults (Proposed FTC on
the bare plant); surface sigma = e_dot + c e with c = 20 1/s: the thesis
surface's slope 1/lambda2 = 50 turns the 20 mm start offset into sigma(0) = 1 m/s,
whose first reaction passes the safety's 0.5 m/s platform-speed limit. The
baselines keep these gains in the experiment presets (only their velocity
filter follows mu there).

One `Gains` value holds every controller's parameters; each controller reads the
ones it uses. The tables print "q/p = 21/19"; since eq. 25 needs 1 < p/q < 2 we
read it as p/q = 21/19 (and l/h = 27/19).

Overrides: `gains.replace(k2=1500)` in code, or in a TOML file

    [controller]
    name = "proposed"
    preset = "simulation"
    [controller.overrides]
    k2 = 1500
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

from app.control.observers import eso1_hurwitz_problem
from app.errors import HapticTeleopError, InputError
from sim.table import Table

# Ranges of a gain override: the thesis's gains span 0.005 (mu) to 2000 (k2); beyond 1e6
# the products in the control law overflow the leg-force range long before anything runs.
MAX_GAIN = 1e6
MAX_EXPONENT_TERM = 999   # l, h, p, q: odd integers such as 27/19


class GainsError(HapticTeleopError, ValueError):
    """A gain outside the range its equation needs."""


@dataclass(frozen=True)
class Gains:
    """Parameters of the sliding surface (25), the reaching laws and the observers."""

    # sliding surface s = e + lambda1 e^(l/h) + lambda2 e_dot^(p/q)  (l, h, p, q odd)
    lambda1: float = 0.1
    lambda2: float = 0.02
    l: int = 27
    h: int = 19
    p: int = 21
    q: int = 19
    # reaching laws (NRL: k1, k2, epsilon, c, eta, r; QPRL: k1, k2, w1; DPRL: k1, k2, w1, w2)
    k1: float = 5.0
    k2: float = 2000.0
    epsilon: float = 0.1
    c: float = 0.2
    eta: float = 0.1
    r: float = 1.1
    w1: float = 0.8      # = m1 of the QPRL (41) and the DPRL (42)
    w2: float = 1.1      # = m2 of the DPRL (42)
    # observers: ESO1 (11) alpha1..3, ESO2 (12) alpha1..2, shared mu [s]
    eso1_alpha1: float = 3.0
    eso1_alpha2: float = 3.0
    eso1_alpha3: float = 1.0
    eso2_alpha1: float = 1.0
    eso2_alpha2: float = 1.0
    mu: float = 0.005
    # NFTSMC (no observer): time constant of its filtered-difference velocity [s];
    # None: mu / eso2_alpha1, so it follows a mu override (see `velocity_filter_s`)
    velocity_tau: float | None = None
    # outside baselines (app/control/baselines.py; choice in the module docstring)
    ct_kp: float = 2000.0   # computed-torque stiffness [1/s^2]
    ct_kd: float = 90.0     # computed-torque damping [1/s]
    sta_c: float = 20.0     # super-twisting surface sigma = e_dot + c e [1/s]
    sta_k1: float = 58.0    # super-twisting k1 |sigma|^(1/2) sgn(sigma) [(units/s^2)/sqrt(units/s)]
    sta_k2: float = 1650.0  # super-twisting integral of k2 sgn(sigma) [units/s^3]

    def __post_init__(self) -> None:
        problems = self.problems()
        if problems:
            name, reason = problems[0]
            raise GainsError(f"gain {name}: {reason}")

    def problems(self) -> list[tuple[str, str]]:
        """(name, reason) for every gain outside its range; empty when all are usable."""
        out = []
        for f in dataclasses.fields(self):
            v = getattr(self, f.name)
            if f.name in ("l", "h", "p", "q"):
                if isinstance(v, bool) or not isinstance(v, int) or v <= 0 or v % 2 == 0:
                    out.append((f.name, f"must be a positive odd integer, got {v!r}"))
            elif f.name == "velocity_tau" and v is None:
                continue
            elif isinstance(v, bool) or not isinstance(v, int | float) or not v > 0:
                out.append((f.name, f"must be a number > 0, got {v!r}"))
        if out:
            return out
        if not 1.0 < self.p / self.q < 2.0:
            out.append(("p", f"eq. 25 needs 1 < p/q < 2, got {self.p}/{self.q}"))
        if not self.l / self.h > self.p / self.q:
            out.append(("l", f"eq. 25 needs l/h > p/q, got {self.l}/{self.h} <= "
                             f"{self.p}/{self.q}"))
        if not self.epsilon < 1.0:
            out.append(("epsilon", f"the NRL needs 0 < epsilon < 1, got {self.epsilon:g}"))
        if not self.r > 1.0:
            out.append(("r", f"the NRL needs r > 1, got {self.r:g}"))
        if not self.w1 < 1.0:
            out.append(("w1", f"the QPRL/DPRL need 0 < w1 < 1, got {self.w1:g}"))
        if not self.w2 > 1.0:
            out.append(("w2", f"the DPRL needs w2 > 1, got {self.w2:g}"))
        reason = eso1_hurwitz_problem(self.eso1_alpha1, self.eso1_alpha2, self.eso1_alpha3)
        if reason:
            out.append(("eso1_alpha3", reason))
        return out

    def replace(self, **changes) -> Gains:
        """A copy with `changes`; an unknown name or a bad value raises GainsError."""
        unknown = [k for k in changes if k not in GAIN_NAMES]
        if unknown:
            raise GainsError(f"unknown gain {unknown[0]!r}; known: {', '.join(GAIN_NAMES)}")
        return dataclasses.replace(self, **changes)

    @property
    def velocity_filter_s(self) -> float:
        """NFTSMC's velocity filter time constant [s]: `velocity_tau`, or mu / eso2_alpha1
        (the velocity quality ESO2 gives) when it is not set."""
        return self.mu / self.eso2_alpha1 if self.velocity_tau is None else self.velocity_tau

    # derived exponents used by the controllers
    @property
    def lh(self) -> float:
        return self.l / self.h

    @property
    def pq(self) -> float:
        return self.p / self.q


GAIN_NAMES = tuple(f.name for f in dataclasses.fields(Gains))

GAIN_PRESETS: dict[str, Gains] = {
    "simulation": Gains(),
    "experiment": Gains(k1=0.1, k2=400.0, mu=0.09, ct_kp=400.0, ct_kd=53.0),
    # Table 5 with mu = 0.01 and a 10 ms velocity filter (mu / alpha1 of ESO2): the
    # experiment gains made to run on a force-controlled plant at 1 kHz (docs/reproduce.md)
    "experiment-adjusted": Gains(k1=0.1, k2=400.0, mu=0.01, ct_kp=400.0, ct_kd=53.0),
}


def preset(name: str) -> Gains:
    """The named preset; GainsError naming the known ones otherwise."""
    try:
        return GAIN_PRESETS[name]
    except KeyError:
        known = ", ".join(GAIN_PRESETS)
        raise GainsError(f"unknown gain preset {name!r}; known: {known}") from None


@dataclass(frozen=True)
class ControllerChoice:
    """A controller by registry name with its gains, as read from a `[controller]` table."""

    name: str
    gains: Gains


def parse_controller_table(table: Table, known_names: tuple[str, ...]) -> ControllerChoice:
    """Read `[controller] name, preset, overrides` (see the module docstring).

    known_names: registry names accepted for `name`. Errors are `InputError`s
    naming the file and the key.
    """
    name = table.string("name", choices=known_names)
    preset_name = table.string("preset", "simulation", choices=tuple(GAIN_PRESETS))
    overrides = table.table("overrides", {})
    changes: dict[str, float] = {}   # the exponents' terms are ints, which are floats here
    for key in list(overrides.data):
        if key not in GAIN_NAMES:
            raise overrides.error(key, f"unknown gain; known: {', '.join(GAIN_NAMES)}")
        if key in ("l", "h", "p", "q"):
            changes[key] = overrides.integer(key, min=1, max=MAX_EXPONENT_TERM)
        else:
            changes[key] = overrides.number(key, positive=True, max=MAX_GAIN)
    overrides.finish()
    table.finish()
    try:
        gains = GAIN_PRESETS[preset_name].replace(**changes)
    except GainsError as exc:
        raise InputError(f"{table.where('overrides')}: {exc}") from None
    return ControllerChoice(name, gains)
