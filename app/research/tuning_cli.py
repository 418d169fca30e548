"""`haptic-teleop tune`: an Optuna study over a controller's gains (app.research.tuning)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from app.errors import InputError

if TYPE_CHECKING:  # optuna is imported where it is used: `haptic-teleop` starts faster
    import optuna

    from app.research.progress import ProgressBar
    from app.research.tuning import TuneJob
    from app.research.tuning_file import TuningSpec


def register(sub: argparse._SubParsersAction) -> None:
    from app.research.cli import _workers

    p = sub.add_parser("tune", help="tune a controller's gains with Optuna (resumable study)")
    p.add_argument("file", help="tuning file (TOML), e.g. app/data/tuning/smoke.toml")
    p.add_argument("--out", required=True, help="output directory (holds the study by default)")
    p.add_argument("--trials", type=_workers, default=20,
                   help="trials to add to the study (default 20)")
    p.add_argument("--storage", default=None,
                   help="Optuna storage URL (default sqlite:///OUT/study.db)")
    p.add_argument("--workers", type=_workers, default=1,
                   help="local worker processes sharing the study (default 1)")
    p.add_argument("--ray", metavar="auto|ADDRESS", default=None,
                   help="run the workers as Ray tasks (auto: local instance; or a cluster "
                        "address, with a storage every node reaches)")
    p.set_defaults(func=cmd_tune)


def check_storage(url: str) -> None:
    import optuna

    try:
        optuna.storages.RDBStorage(url)
    except (ValueError, ImportError) as exc:
        raise InputError(f"--storage {url}: not a usable Optuna storage ({exc})") from None
    except Exception as exc:  # noqa: BLE001 - SQLAlchemy's own errors: say which URL failed
        raise InputError(f"--storage {url}: cannot open ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0]})") from None


def cmd_tune(args: argparse.Namespace) -> int:
    from app.research.progress import ProgressBar
    from app.research.tuning import TuneJob, open_study, run_job, split_trials
    from app.research.tuning_file import load_tuning
    from app.research.tuning_report import write_report
    from app.research.workers import LocalPool, make_executor

    spec = load_tuning(args.file)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")
    out.mkdir(parents=True, exist_ok=True)
    storage = args.storage or f"sqlite:///{(out / 'study.db').resolve()}"
    check_storage(storage)
    study = open_study(spec.name, storage, spec.sampler, spec.seed)
    before = len(study.trials)
    print(f"study {spec.name}: {before} trials so far in {storage}; adding {args.trials}",
          file=sys.stderr)
    spec_path = str(Path(args.file).resolve())
    counts = split_trials(args.trials, args.workers if args.ray is None else max(
        args.workers, 1))
    jobs = [TuneJob(spec_path, storage, n, spec.seed + i) for i, n in enumerate(counts)]
    bar = ProgressBar(before + args.trials, sys.stderr, label="trials", already=before)
    with make_executor(args.workers, args.ray) as executor:
        if args.ray is None and len(jobs) == 1:
            _run_here(spec, study, jobs[0], bar)
        else:
            for _, n in executor.map_unordered(run_job, jobs):
                bar.advance(n)
        study = open_study(spec.name, storage, spec.sampler, spec.seed)
        report_executor = executor if args.ray is not None else LocalPool(args.workers)
        write_report(spec, study, out, report_executor)
    print(f"study {spec.name}: {len(study.trials)} trials, best {study.best_value:.6g} "
          f"{dict(study.best_params)}; wrote {out / 'best_gains.toml'}, {out / 'report.md'}")
    return 0


def _run_here(spec: TuningSpec, study: optuna.Study, job: TuneJob, bar: ProgressBar) -> None:
    from app.research.tuning import make_sampler, spec_objective

    study.sampler = make_sampler(spec.sampler, job.seed + 1000 * len(study.trials))
    study.optimize(spec_objective(spec), n_trials=job.trials,
                   callbacks=[lambda _s, _t: bar.advance()])
