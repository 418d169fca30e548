"""Automatic gain tuning with Optuna: the study, its objective and its workers.

A trial proposes the tuned gains (TPE by default, CMA-ES as an option) on top
of the spec's preset. Before anything runs, the stability analysis of the
sampled loop (`app.research.stability`) rejects a candidate it finds unstable:
it scores `failure` without a run. Otherwise the trial runs the training draws
one by one; a safe stop ends the trial at once with a failure score, and the
running mean is reported after each draw so Optuna's median pruner can stop a
clearly bad trial early.

The study lives in an Optuna storage (SQLite by default), so it resumes where
it stopped, and several workers (local processes or Ray tasks) share it, each
running its share of the trials.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

from app.research.campaign_file import draw_config, draws
from app.research.run_config import RunConfig
from app.research.tuning_file import GainRange, Objective, TuningSpec

if TYPE_CHECKING:  # optuna is imported where it is used: `haptic-teleop` starts faster
    import optuna

    from app.research.stability import Analysis

MAE_SCALE = 1000.0   # m -> mm and rad -> mrad in the objective


def score(row: dict, objective: Objective) -> float:
    """The objective of one run's row (lower is better).

    A safe stop scores between `failure` (at the end of the run) and 2 `failure`
    (at its start), so the search still sees which failures came closer.
    """
    if row["outcome"] != "ok":
        ran = min(max(row["simulated_s"] / row["duration_s"], 0.0), 1.0)
        return objective.failure * (2.0 - ran)
    from app.haptics.tracking import AXES

    mae = sum(row[f"mae_{a}"] for a in AXES) * MAE_SCALE
    value = (objective.mae * mae + objective.chattering * row["chattering_n_per_s"]
             + objective.effort * row["rms_tau_n"])
    return value if math.isfinite(value) else objective.failure


def rejected_score(objective: Objective, decay_rate_per_s: float) -> float:
    """Score of a candidate the analysis rejects: 2 to 3 `failure`, worse the faster its
    slowest mode grows, so the search is led back towards the stable region."""
    return objective.failure * (2.0 + min(1.0, max(0.0, -decay_rate_per_s) / 10.0))


def make_sampler(kind: str, seed: int | None) -> optuna.samplers.BaseSampler:
    import optuna

    if kind == "cmaes":
        return optuna.samplers.CmaEsSampler(seed=seed, warn_independent_sampling=False)
    return optuna.samplers.TPESampler(seed=seed)


def suggest(trial: optuna.Trial, space: tuple[GainRange, ...]) -> dict:
    return {g.name: trial.suggest_float(g.name, g.low, g.high, log=g.log) for g in space}


def open_study(name: str, storage: str, sampler: str = "tpe",
               seed: int | None = 0) -> optuna.Study:
    """Create or resume the study `name` in `storage` (an Optuna storage URL)."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    return optuna.create_study(study_name=name, storage=storage, direction="minimize",
                               sampler=make_sampler(sampler, seed), load_if_exists=True,
                               pruner=optuna.pruners.MedianPruner(n_startup_trials=4,
                                                                  n_warmup_steps=0))


def training_configs(spec: TuningSpec, gains: dict) -> list[RunConfig]:
    overrides = tuple(sorted(gains.items()))
    return [draw_config(spec.task, d, spec.controller, spec.preset, overrides)
            for d in draws(spec.training)]


def precheck(spec: TuningSpec, gains: dict, kappas: dict[str, float]) -> Analysis | None:
    """The stability analysis of a candidate (None when the spec does not ask for it)."""
    from app.control.gains import GAIN_PRESETS, GainsError
    from app.research.stability import analyze

    try:
        g = GAIN_PRESETS[spec.preset].replace(**gains)
    except GainsError:
        return None
    return analyze(spec.controller, g, PERIOD_S, kappas)


PERIOD_S = 0.001  # the device's control period [s]


def spec_objective(spec: TuningSpec, run_fn: Callable[[RunConfig], dict] | None = None
                   ) -> Callable[[optuna.Trial], float]:
    """The trial function of a tuning spec (see the module docstring)."""
    import optuna

    from app.research.runs import run
    from app.research.stability import inertia_ratios

    run_fn = run_fn or run
    kappas = None
    if spec.precheck:
        from app.devices.description import DeviceDescription

        kappas = inertia_ratios(DeviceDescription.default(), spec.task.nominal,
                                spec.task.nominal_file)

    def objective(trial: optuna.Trial) -> float:
        gains = suggest(trial, spec.space)
        if kappas is not None:
            analysis = precheck(spec, gains, kappas)
            if analysis is not None:
                trial.set_user_attr("stability_margin", analysis.margin)
                if not analysis.stable:
                    trial.set_user_attr("outcome", "rejected: unstable by the analysis")
                    return rejected_score(spec.objective, analysis.decay_rate_per_s)
        total = 0.0
        configs = training_configs(spec, gains)
        for i, config in enumerate(configs):
            row = run_fn(config)
            value = score(row, spec.objective)
            if row["outcome"] != "ok":
                trial.set_user_attr("outcome", row["outcome"])
                return value
            total += value
            trial.report(total / (i + 1), i)
            if trial.should_prune():
                trial.set_user_attr("outcome", "pruned")
                raise optuna.TrialPruned()
        trial.set_user_attr("outcome", "ok")
        return total / len(configs)
    return objective


@dataclass(frozen=True)
class TuneJob:
    """One worker's share of a study: picklable, for a process or a Ray task."""

    spec_path: str
    storage: str
    trials: int
    seed: int


def run_job(job: TuneJob) -> int:
    """Run `job.trials` trials of the spec's study; return how many were run."""
    from app.research.tuning_file import load_tuning

    spec = load_tuning(job.spec_path)
    study = open_study(spec.name, job.storage, spec.sampler, job.seed)
    # A resumed study gets a fresh sampler seed, so its random start-up trials do not
    # repeat the first invocation's.
    study.sampler = make_sampler(spec.sampler, job.seed + 1000 * len(study.trials))
    study.optimize(spec_objective(spec), n_trials=job.trials)
    return job.trials


def split_trials(trials: int, workers: int) -> list[int]:
    workers = max(1, min(workers, trials))
    return [trials // workers + (1 if i < trials % workers else 0) for i in range(workers)]
