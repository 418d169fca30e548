"""Research figures: campaign throughput on 1 and 2 worker processes, tuning throughput.

- campaign_runs_per_min_1w / _2w: the smoke campaign (8 runs of 2 s) on a local pool of 1
  and 2 spawned worker processes, fresh output directory each time; process start-up
  (imports, compiled-kernel cache load) is included, as a user sees it. Their ratio
  approaches the number of cores only when runs outweigh the start-up.
- tune_trials_per_min: trials of the smoke study (2 training draws of 2 s) in this
  process, in a fresh SQLite study; candidates the stability analysis rejects cost no run.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SMOKE_CAMPAIGN = ROOT / "app" / "data" / "campaigns" / "smoke.toml"
SMOKE_TUNING = ROOT / "app" / "data" / "tuning" / "smoke.toml"
TUNE_TRIALS = 6


def _campaign_rate(workers: int) -> float:
    from app.research.campaign import run_campaign
    from app.research.campaign_file import load_campaign
    from app.research.workers import LocalPool

    spec = load_campaign(SMOKE_CAMPAIGN)
    with tempfile.TemporaryDirectory() as out:
        start = time.perf_counter()
        with LocalPool(workers, spawn_single=True) as pool:
            rows = run_campaign(spec, Path(out), pool, log=lambda _m: None)
        elapsed = time.perf_counter() - start
    return len(rows) / elapsed * 60.0


def campaign_runs_per_min_1w() -> float:
    return _campaign_rate(1)


def campaign_runs_per_min_2w() -> float:
    return _campaign_rate(2)


def tune_trials_per_min() -> float:
    from app.research.tuning import open_study, spec_objective
    from app.research.tuning_file import load_tuning

    spec = load_tuning(SMOKE_TUNING)
    with tempfile.TemporaryDirectory() as out:
        study = open_study(spec.name, f"sqlite:///{Path(out) / 'study.db'}", spec.sampler, 0)
        objective = spec_objective(spec)
        start = time.perf_counter()
        study.optimize(objective, n_trials=TUNE_TRIALS)
        elapsed = time.perf_counter() - start
    return TUNE_TRIALS / elapsed * 60.0


BENCHMARKS = {
    "campaign_runs_per_min_1w": campaign_runs_per_min_1w,
    "campaign_runs_per_min_2w": campaign_runs_per_min_2w,
    "tune_trials_per_min": tune_trials_per_min,
}
