"""Run the benchmarks and print their figures (medians); no pass/fail.

    python bench/run.py [--json] [NAME ...]

With --json, stdout holds one JSON object {NAME: value} and nothing else.

Each `bench/bench_*.py` module exposes `BENCHMARKS`, a dict of
name -> zero-argument function returning the figure (a float, in the unit the
name ends with: `_us`, `_ms`, `_s`, `_hz`, `_rtf`).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.util
import json
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))


def discover() -> dict[str, Callable[[], float]]:
    """Every `BENCHMARKS` entry of bench/bench_*.py, by name."""
    found: dict[str, Callable[[], float]] = {}
    for path in sorted(HERE.glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        if spec is None or spec.loader is None:  # only for a path that is not a .py file
            raise ImportError(f"{path}: cannot be loaded as a Python module")
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        found.update(module.BENCHMARKS)
    return found


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", action="store_true", help="print one JSON object {NAME: value}")
    parser.add_argument("names", nargs="*", help="benchmarks to run (default: all)")
    args = parser.parse_args(argv)
    benchmarks = discover()
    unknown = [n for n in args.names if n not in benchmarks]
    if unknown:
        print(f"bench/run.py: unknown benchmark(s) {', '.join(unknown)}; "
              f"known: {', '.join(benchmarks)}", file=sys.stderr)
        return 2
    results = {}
    with _stdout_to_stderr(args.json):
        for name in args.names or list(benchmarks):
            results[name] = float(benchmarks[name]())
            if not args.json:
                print(f"{name:28s} {results[name]:12.3f}", flush=True)
    if args.json:
        print(json.dumps(results), flush=True)
    return 0


@contextlib.contextmanager
def _stdout_to_stderr(enabled: bool) -> Iterator[None]:
    """With --json, anything a benchmark prints (a server's banner, a child process's
    output) goes to stderr, at the file-descriptor level: stdout carries the JSON only."""
    if not enabled:
        yield
        return
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)


if __name__ == "__main__":
    sys.exit(main())
