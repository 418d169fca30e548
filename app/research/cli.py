"""Subcommands `campaign`, `tune`, `analyze` and `identify` (see app/research)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from app.errors import InputError


def _workers(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number of workers, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {n}")
    return n


def register(sub: argparse._SubParsersAction) -> None:
    p = sub.add_parser("campaign", help="run a Monte Carlo / grid campaign of runs and "
                       "summarize its metrics")
    p.add_argument("file", help="campaign file (TOML), e.g. app/data/campaigns/smoke.toml")
    p.add_argument("--out", required=True, help="output directory (reused to resume)")
    p.add_argument("--workers", type=_workers, default=None,
                   help="local worker processes (default: the number of cores)")
    p.add_argument("--ray", metavar="auto|ADDRESS", default=None,
                   help="run as Ray tasks: auto starts or joins a local instance, an address "
                        "joins a cluster")
    p.set_defaults(func=cmd_campaign)
    from app.research import identify_cli, stability_cli, tuning_cli

    tuning_cli.register(sub)
    stability_cli.register(sub)
    identify_cli.register(sub)


def _check_out(out: Path) -> None:
    if out.exists() and not out.is_dir():
        raise InputError(f"--out {out}: exists and is not a directory")


def cmd_campaign(args: argparse.Namespace) -> int:
    from app.research.campaign import run_campaign
    from app.research.campaign_file import load_campaign
    from app.research.workers import make_executor

    spec = load_campaign(args.file)
    out = Path(args.out)
    _check_out(out)
    with make_executor(args.workers, args.ray) as executor:
        rows = run_campaign(spec, out, executor, stream=sys.stderr)
    stops = sum(r["outcome"] != "ok" for r in rows)
    print(f"campaign {spec.name}: {len(rows)} runs ({stops} safe stops); wrote "
          f"{out / 'results.parquet'}, {out / 'summary.md'}, {out / 'boxplots.png'}")
    return 0
