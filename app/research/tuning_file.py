"""The tuning file (TOML): controller, gains to tune, training and held-out draws, objective.

    name = "smoke"
    [task]                       # as in a campaign file
    kind = "table2"
    duration = 2.0
    start = "on-trajectory"
    [controller]
    name = "proposed"
    preset = "experiment"        # the gains not tuned come from this preset
    [gains]                      # each: bounds and scale
    k2 = { min = 100.0, max = 5000.0, log = true }
    mu = { min = 0.003, max = 0.09, log = true }
    [training]                   # the scenarios the study sees (factors as in a campaign)
    method = "latin"
    count = 2
    seed = 1
    [training.fault_draws]
    legs = [1, 3]
    rho = [0.0, 0.6]
    bias = [-1.0, 1.0]
    onset = [0.5, 1.5]
    [held_out]                   # the scenarios of the report, never seen by the study;
    count = 2                    # the training factors with another seed unless given here
    seed = 1001
    [objective]                  # weights of: sum of the six MAEs in mm and mrad,
    mae = 1.0                    # chattering [per N/s], effort (RMS leg force) [per N]
    chattering = 1e-4
    effort = 0.1
    failure = 1000.0             # score of a safe stop (or an unstable candidate)
    [search]
    sampler = "tpe"              # or "cmaes"
    seed = 0
    precheck = true              # reject candidates the stability analysis finds unstable
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from app.research.campaign_file import (
    DrawPlan,
    TaskSpec,
    parse_draw_factors,
    parse_sampling,
    parse_task,
)
from sim.table import Table, load_toml

SAMPLERS = ("tpe", "cmaes")


@dataclass(frozen=True)
class GainRange:
    name: str
    low: float
    high: float
    log: bool = False


@dataclass(frozen=True)
class Objective:
    """score = mae * (sum of MAEs [mm, mrad]) + chattering * [N/s] + effort * RMS force [N]."""

    mae: float = 1.0
    chattering: float = 1e-4
    effort: float = 0.1
    failure: float = 1000.0


@dataclass(frozen=True)
class TuningSpec:
    name: str
    source: str
    task: TaskSpec
    controller: str
    preset: str
    space: tuple[GainRange, ...]
    training: DrawPlan
    held_out: DrawPlan
    objective: Objective
    sampler: str = "tpe"
    seed: int = 0
    precheck: bool = True


def load_tuning(path: str | Path) -> TuningSpec:
    """Read and validate a tuning file; errors are `InputError`s naming file and key."""
    path = Path(path)
    return parse_tuning(load_toml(path), path.parent)


def _space(t: Table) -> tuple[GainRange, ...]:
    from app.control.gains import GAIN_NAMES

    out = []
    for name in list(t.data):
        if name not in GAIN_NAMES or name in ("l", "h", "p", "q"):
            raise t.error(name, "not a tunable gain; tunable: "
                          + ", ".join(g for g in GAIN_NAMES if g not in ("l", "h", "p", "q")))
        g = t.table(name)
        low, high = g.number("min", positive=True), g.number("max", positive=True)
        log = g.boolean("log", False)
        g.finish()
        if not high > low:
            raise t.error(name, f"max must be > min, got min {low:g}, max {high:g}")
        out.append(GainRange(name, low, high, log))
    t.finish()
    if not out:
        raise t.error(None, "no gains to tune: add e.g. k2 = { min = 100.0, max = 5000.0 }")
    return tuple(out)


def _plan(t: Table, base: Path, inherit: tuple | None = None) -> DrawPlan:
    has_factors = any(k in t for k in ("faults", "fault_draws", "plant", "seeds"))
    if has_factors or inherit is None:
        faults, plant, seeds = parse_draw_factors(t, base)
    else:
        faults, plant, seeds = inherit
    sampling = Table({k: v for k, v in t.data.items() if k in ("method", "count", "seed")},
                     t.source, t.prefix)
    if "method" not in sampling and "count" in sampling:  # a count means sampled draws
        sampling.data = {**sampling.data, "method": "latin"}
    for k in ("method", "count", "seed"):
        t.raw(k, None)
    t.finish()
    return parse_sampling(sampling, faults, plant, seeds)


def parse_tuning(doc: Table, base: Path = Path(".")) -> TuningSpec:
    from app.control.gains import GAIN_PRESETS
    from app.research.stability import SUPPORTED

    name = doc.string("name", "study")
    task = parse_task(doc.table("task"), base)
    c = doc.table("controller")
    controller = c.string("name", choices=tuple(SUPPORTED))
    preset = c.string("preset", "simulation", choices=tuple(GAIN_PRESETS))
    c.finish()
    space = _space(doc.table("gains"))
    tr = doc.table("training")
    training = _plan(tr, base)
    held_out = _plan(doc.table("held_out", {}), base,
                     inherit=(training.faults, training.plant, training.seeds))
    if held_out == training:
        raise doc.error("held_out", "the held-out draws equal the training draws: give "
                                    "held_out a different seed or its own faults")
    o = doc.table("objective", {})
    objective = Objective(o.number("mae", 1.0, min=0.0), o.number("chattering", 1e-4, min=0.0),
                          o.number("effort", 0.1, min=0.0),
                          o.number("failure", 1000.0, positive=True))
    o.finish()
    s = doc.table("search", {})
    sampler = s.string("sampler", "tpe", choices=SAMPLERS)
    seed = s.integer("seed", 0)
    precheck = s.boolean("precheck", True)
    s.finish()
    doc.finish()
    return TuningSpec(name, doc.source, task, controller, preset, space, training, held_out,
                      objective, sampler, seed, precheck)
