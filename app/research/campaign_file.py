"""The campaign file (TOML): a task, factors, a sampling plan; expanded into `RunConfig`s.

    name = "smoke"
    [task]
    kind = "table2"            # table2 | table4: eq. 38 tracking on the MuJoCo device
    duration = 2.0             # [s] per run
    start = "rest"             # or "on-trajectory"
    nominal = "rigid-top"      # the controllers' model; "estimated" needs nominal_file
    [factors]
    controllers = ["proposed", "nftsmc"]
    presets = ["simulation"]   # gain presets
    overrides = [{}, { k2 = 1500 }]   # gain override sets (each crossed with the rest)
    faults = ["simulation", "none"]   # presets or fault files ...
    [factors.fault_draws]      # ... or random constant faults (random/latin only)
    legs = [1, 3]              # number of faulty legs, min and max
    rho = [0.0, 0.6]           # lost fraction of each faulty leg
    bias = [-1.0, 1.0]         # [N]
    onset = [1.0, 10.0]        # [s]
    [factors.plant]            # each a list of levels, or { min, max } (random/latin)
    payload_pct = [0.0]        # handle mass change [%]
    com_offset_mm = [0.0]      # handle COM height change [mm]
    leg_noise_counts = [0.0]   # encoder noise std [counts]
    disturbance = [true]       # f_d on/off
    seeds = [1, 2]
    [sampling]
    method = "grid"            # grid | random | latin; count and seed for random/latin
    [plots]
    heatmap = { metric = "mae_roll", x = "rho_max", y = "onset_s" }

Controllers, presets and override sets are crossed with every sampled draw, so
every controller meets the same faults (paired comparisons).
"""

from __future__ import annotations

import itertools
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeAlias

import numpy as np

from app.research.run_config import TASKS, FaultDraw, RunConfig
from sim.table import Table, load_toml

SAMPLING = ("grid", "random", "latin")
PLANT_FACTORS = {"payload_pct": 0.0, "com_offset_mm": 0.0, "leg_noise_counts": 0.0,
                 "disturbance": True}


@dataclass(frozen=True)
class Range:
    """A continuous factor sampled uniformly in [low, high]."""

    low: float
    high: float

    def at(self, u: float) -> float:
        return self.low + u * (self.high - self.low)


# A plant factor's levels: a grid's values (numbers, or true/false) or a continuous range.
Levels: TypeAlias = "tuple[float, ...] | tuple[bool, ...] | Range"


@dataclass(frozen=True)
class FaultDraws:
    """Random constant faults on `legs` = (min, max) legs; rho, bias [N], onset [s] ranges."""

    legs: tuple[int, int]
    rho: Range
    bias: Range
    onset: Range


@dataclass(frozen=True)
class TaskSpec:
    kind: str
    duration: float
    start: str = "rest"
    nominal: str = "rigid-top"
    nominal_file: str | None = None


@dataclass(frozen=True)
class Heatmap:
    metric: str
    x: str
    y: str


@dataclass(frozen=True)
class DrawPlan:
    """What varies between draws (faults, plant, seed) and how it is sampled."""

    faults: tuple[str, ...] | FaultDraws
    plant: dict[str, Levels]   # factor name (PLANT_FACTORS) -> its levels
    seeds: tuple[int, ...]
    method: str = "grid"
    count: int = 1
    seed: int = 0


@dataclass(frozen=True)
class CampaignSpec:
    name: str
    source: str
    task: TaskSpec
    controllers: tuple[str, ...]
    presets: tuple[str, ...]
    overrides: tuple[tuple[tuple[str, float], ...], ...]
    plan: DrawPlan
    heatmap: Heatmap | None = None


def load_campaign(path: str | Path) -> CampaignSpec:
    """Read and validate a campaign file; errors are `InputError`s naming file and key."""
    path = Path(path)
    return parse_campaign(load_toml(path), path.parent)


def _levels(t: Table, key: str, default: float | bool, kind: str) -> Levels:
    if key not in t:
        return (default,)
    value = t.raw(key)
    if isinstance(value, dict):
        r = t.table(key)
        low, high = r.number("min"), r.number("max")
        r.finish()
        if high < low:
            raise t.error(key, f"max must be >= min, got {low:g} > {high:g}")
        return Range(low, high)
    if not isinstance(value, list) or not value:
        raise t.error(key, "expected a non-empty list of levels or a { min, max } table")
    if kind == "bool":
        if not all(isinstance(v, bool) for v in value):
            raise t.error(key, f"expected a list of true/false, got {value!r}")
        return tuple(value)
    return t.vector(key)


def _pair(t: Table, key: str, lo: float | None = None, hi: float | None = None) -> Range:
    v = t.vector(key, 2)
    if v[1] < v[0]:
        raise t.error(key, f"expected [min, max] with min <= max, got {list(v)}")
    if (lo is not None and v[0] < lo) or (hi is not None and v[1] > hi):
        raise t.error(key, f"must lie in [{lo:g}, {hi:g}], got {list(v)}")
    return Range(*v)


def parse_task(t: Table, base: Path) -> TaskSpec:
    from app.model.dynamics import NOMINAL_MODELS

    kind = t.string("kind", choices=TASKS)
    duration = t.number("duration", positive=True)
    start = t.string("start", "rest", choices=("rest", "on-trajectory"))
    nominal = t.string("nominal", "rigid-top", choices=NOMINAL_MODELS)
    nominal_file = t.string("nominal_file", None)
    if nominal == "estimated" and nominal_file is None:
        raise t.error("nominal_file", 'missing: nominal = "estimated" needs the model file of '
                                      "`haptic-teleop identify`")
    if nominal_file is not None:
        nominal_file = str((base / nominal_file).resolve())
        if not Path(nominal_file).is_file():
            raise t.error("nominal_file", f"file not found: {nominal_file}")
    t.finish()
    return TaskSpec(kind, duration, start, nominal, nominal_file)


def parse_overrides(t: Table, key: str) -> tuple[tuple[tuple[str, float], ...], ...]:
    from app.control.gains import GAIN_NAMES, GAIN_PRESETS, GainsError

    if key not in t:
        return ((),)
    out = []
    for i, o in enumerate(t.tables(key)):
        changes = []
        for name in list(o.data):
            if name not in GAIN_NAMES:
                raise o.error(name, f"unknown gain; known: {', '.join(GAIN_NAMES)}")
            v = o.integer(name, min=1) if name in ("l", "h", "p", "q") else o.number(
                name, positive=True)
            changes.append((name, v))
        o.finish()
        try:
            GAIN_PRESETS["simulation"].replace(**dict(changes))
        except GainsError as exc:
            raise t.error(f"{key}[{i}]", str(exc)) from None
        out.append(tuple(sorted(changes)))
    return tuple(out) or ((),)


def parse_campaign(doc: Table, base: Path = Path(".")) -> CampaignSpec:
    from app.control.controllers import CONTROLLERS
    from app.control.gains import GAIN_PRESETS

    name = doc.string("name", "campaign")
    task = parse_task(doc.table("task"), base)
    f = doc.table("factors")
    controllers = f.raw("controllers")
    if not isinstance(controllers, list) or not controllers:
        raise f.error("controllers", f"expected a non-empty list of names, got {controllers!r}")
    controllers = tuple(controllers)
    for c in controllers:
        if c not in CONTROLLERS:
            raise f.error("controllers", f"unknown controller {c!r}; known: "
                                         f"{', '.join(CONTROLLERS)}")
    presets = tuple(f.raw("presets", ["simulation"]))
    for p in presets:
        if p not in GAIN_PRESETS:
            raise f.error("presets", f"unknown gain preset {p!r}; known: {', '.join(GAIN_PRESETS)}")
    overrides = parse_overrides(f, "overrides")
    faults, plant, seeds = parse_draw_factors(f, base)
    f.finish()
    plan = parse_sampling(doc.table("sampling", {}), faults, plant, seeds)
    heatmap = None
    if "plots" in doc:
        pl = doc.table("plots")
        if "heatmap" in pl:
            h = pl.table("heatmap")
            from app.research.runs import METRIC_NAMES

            factors = tuple(RunConfig("table2", 1.0, "proposed").factor_columns())
            heatmap = Heatmap(h.string("metric", choices=METRIC_NAMES),
                              h.string("x", choices=factors), h.string("y", choices=factors))
            h.finish()
        pl.finish()
    doc.finish()
    return CampaignSpec(name, doc.source, task, controllers, presets, overrides, plan, heatmap)


def parse_draw_factors(f: Table, base: Path
                       ) -> tuple[tuple[str, ...] | FaultDraws, dict[str, Levels], tuple[int, ...]]:
    """(faults, plant, seeds) from a table with faults | fault_draws, plant, seeds."""
    from app.control.faults import FAULT_PRESETS

    if "fault_draws" in f and "faults" in f:
        raise f.error("fault_draws", "give either faults (a list) or fault_draws, not both")
    if "fault_draws" in f:
        d = f.table("fault_draws")
        legs = d.vector("legs", 2)
        if not (1 <= legs[0] <= legs[1] <= 6) or any(v != int(v) for v in legs):
            raise d.error("legs", f"expected [min, max] leg counts in 1..6, got {list(legs)}")
        faults: tuple[str, ...] | FaultDraws = FaultDraws(
            (int(legs[0]), int(legs[1])), _pair(d, "rho", 0.0, 1.0), _pair(d, "bias"),
            _pair(d, "onset", 0.0))
        d.finish()
    else:
        names = tuple(f.raw("faults", ["simulation"]))
        for spec in names:
            if not isinstance(spec, str) or (spec not in FAULT_PRESETS
                                             and not (base / spec).is_file()):
                raise f.error("faults", f"{spec!r} is neither a fault preset "
                                        f"({', '.join(FAULT_PRESETS)}) nor a fault file")
        faults = tuple(s if s in FAULT_PRESETS else str((base / s).resolve()) for s in names)
    p = f.table("plant", {})
    plant = {k: _levels(p, k, v, "bool" if isinstance(v, bool) else "number")
             for k, v in PLANT_FACTORS.items()}
    p.finish()
    seeds = f.raw("seeds", [0])
    if not isinstance(seeds, list) or not seeds or not all(
            isinstance(s, int) and not isinstance(s, bool) for s in seeds):
        raise f.error("seeds", f"expected a non-empty list of integers, got {seeds!r}")
    return faults, plant, tuple(seeds)


def parse_sampling(s: Table, faults: tuple[str, ...] | FaultDraws, plant: dict[str, Levels],
                   seeds: tuple[int, ...]) -> DrawPlan:
    """method, count, seed of `s` (checked against the factors) into a `DrawPlan`."""
    method = s.string("method", "grid", choices=SAMPLING)
    count = s.integer("count", 1, min=1)
    seed = s.integer("seed", 0)
    s.finish()
    if method == "grid":
        if isinstance(faults, FaultDraws):
            raise s.error("method", "fault_draws need random or latin sampling (with a count)")
        ranged = [k for k, v in plant.items() if isinstance(v, Range)]
        if ranged:
            raise s.error("method", f"plant factor {ranged[0]} is a range; grid needs levels")
    return DrawPlan(faults, plant, seeds, method, count, seed)


# -- expansion ---------------------------------------------------------------------------
def _unit_samples(method: str, count: int, dims: int, rng: np.random.Generator) -> np.ndarray:
    """(count, dims) points in [0, 1): plain uniform, or a Latin hypercube."""
    if method == "random":
        return rng.random((count, dims))
    strata = np.stack([rng.permutation(count) for _ in range(dims)], axis=1)
    return (strata + rng.random((count, dims))) / count


def _round(x: float) -> float:
    """Plain float, 6 decimals: the value a draw's key hashes (same in every process)."""
    return round(float(x), 6)


def _pick(levels: Sequence[Any] | Range, u: float) -> Any:
    """The level at u in [0, 1): a range's value there, or the level of u's stratum."""
    if isinstance(levels, Range):
        return levels.at(u)
    return levels[min(int(u * len(levels)), len(levels) - 1)]


def draws(spec: DrawPlan) -> list[dict]:
    """The sampled draws: each a dict of faults, plant factors and seed."""
    plant_names = list(spec.plant)
    if spec.method == "grid":
        # parse_sampling refuses fault_draws and ranges with grid sampling: levels only here
        assert not isinstance(spec.faults, FaultDraws)
        grid: list[tuple[float, ...] | tuple[bool, ...]] = []
        for k in plant_names:
            factor = spec.plant[k]
            assert not isinstance(factor, Range)
            grid.append(factor)
        out = []
        for faults, *values, seed in itertools.product(spec.faults, *grid, spec.seeds):
            out.append({"faults": faults, **dict(zip(plant_names, values)), "seed": seed})
        return out
    rng = np.random.default_rng(spec.seed)
    dims = len(plant_names) + 1 + (14 if isinstance(spec.faults, FaultDraws) else 1)
    u = _unit_samples(spec.method, spec.count, dims, rng)
    out = []
    for row in u:
        d = {k: _pick(spec.plant[k], row[i]) for i, k in enumerate(plant_names)}
        d = {k: v if isinstance(v, bool) else _round(v) for k, v in d.items()}
        d["seed"] = int(_pick(spec.seeds, row[len(plant_names)]))
        r = row[len(plant_names) + 1:]
        if isinstance(spec.faults, FaultDraws):
            fd = spec.faults
            n = fd.legs[0] + min(int(r[0] * (fd.legs[1] - fd.legs[0] + 1)),
                                 fd.legs[1] - fd.legs[0])
            legs = tuple(sorted(int(x) + 1 for x in rng.permutation(6)[:n]))
            d["faults"] = FaultDraw(legs, tuple(_round(fd.rho.at(x)) for x in r[2:2 + n]),
                                    tuple(_round(fd.bias.at(x)) for x in r[8:8 + n]),
                                    _round(fd.onset.at(r[1])))
        else:
            d["faults"] = _pick(spec.faults, r[0])
        out.append(d)
    return out


def expand(spec: CampaignSpec) -> list[RunConfig]:
    """Every run of the campaign: each draw crossed with controllers, presets, overrides."""
    return [run for d in draws(spec.plan) for run in runs_of_draw(spec, d)]


def runs_of_draw(spec: CampaignSpec, d: dict) -> list[RunConfig]:
    """The runs of draw `d`: crossed with controllers, presets and override sets."""
    return [draw_config(spec.task, d, controller, preset, overrides)
            for controller, preset, overrides in itertools.product(
                spec.controllers, spec.presets, spec.overrides)]


def draw_config(t: TaskSpec, d: dict, controller: str, preset: str,
                overrides: tuple[tuple[str, float], ...]) -> RunConfig:
    """The resolved run of task `t` on draw `d` (see `draws`)."""
    return RunConfig(
        task=t.kind, duration=t.duration, controller=controller, preset=preset,
        overrides=overrides, faults=d["faults"], payload_pct=float(d["payload_pct"]),
        com_offset_mm=float(d["com_offset_mm"]), leg_noise_counts=float(d["leg_noise_counts"]),
        disturbance=bool(d["disturbance"]), seed=int(d["seed"]), start=t.start,
        nominal=t.nominal, nominal_file=t.nominal_file)
