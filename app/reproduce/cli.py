"""`haptic-teleop reproduce NAME --out DIR`: the thesis's Figure 5 and Tables 2, 4, 6, 8, 9."""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable, Iterator
from pathlib import Path

from app.errors import InputError, Interrupted
from app.interrupts import catch_interrupts
from app.output_paths import check_output_dir
from sim.table import MAX_DURATION_S


def register(sub: argparse._SubParsersAction) -> None:
    from app.reproduce.tables import NAMES

    p = sub.add_parser("reproduce", help="reproduce the thesis's Figure 5 (fig5), Tables 2 "
                       "and 4 (table2, table4), the experiment's Tables 6 and 8 in simulation "
                       "(table6, table8) or Table 9 (table9) on the simulated device")
    p.add_argument("name", choices=(*NAMES, "table9"), help="what to reproduce")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.add_argument("--start", choices=("rest", "on-trajectory"), default="rest",
                   help="tables: start at rest at home (default, as the real device) or at "
                   "rest on the trajectory's first pose")
    p.add_argument("--plant", choices=("bare", "haptic"), default=None,
                   help="simulated plant: the thesis's bare platform (bare, default of the "
                   "tables 2-8) or ours with the F/T sensor and handle (haptic, default of "
                   "table9)")
    p.add_argument("--nominal", choices=("rigid-top", "platform", "identified", "estimated"),
                   default=None,
                   help="nominal model: the thesis's platform alone (platform, default on the "
                   "bare plant), the platform with sensor and handle (rigid-top, default of "
                   "tables on the haptic plant), or the whole mechanism linearized at home "
                   "(identified, default of table9), or the model `identify` fitted "
                   "(estimated, with --nominal-file)")
    p.add_argument("--nominal-file", metavar="MODEL.toml", default=None,
                   help="the model file of --nominal estimated (from `haptic-teleop identify`)")
    p.add_argument("--skip-sensitivity", action="store_true",
                   help="table2/4: do not rerun Proposed FTC to explain axes above the thesis")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="tables: simulated time [s] (default 20; table9: 30)")
    p.set_defaults(func=_run)


def _run(args: argparse.Namespace) -> int:
    from app.reproduce import tables as reproduce

    if (args.nominal == "estimated") != (args.nominal_file is not None):
        raise InputError("--nominal-file goes with --nominal estimated, and only with it")
    if args.nominal_file is not None:
        from app.model.model_file import load_model

        load_model(args.nominal_file)  # a bad model file fails here, before anything runs
    out = check_output_dir(args.out)
    if args.name == "fig5":
        _make_dir(out)
        reproduce.reproduce_fig5(out)
        return 0
    if args.name == "table9":
        from app.reproduce import table9

        duration = _duration(args, table9.Table9Settings.duration, table9.FAULT_START)
        print(f"table9: NFTSMC, FTC-NFTSMC1, Proposed FTC and the baselines; "
              f"{', '.join(table9.GAIN_SETS)} gains; {duration:g} s each", flush=True)
        settings9 = table9.Table9Settings(duration=duration,
                                          nominal=args.nominal or table9.Table9Settings.nominal,
                                          nominal_file=args.nominal_file,
                                          plant=args.plant or table9.Table9Settings.plant)
        _make_dir(out)
        with _interruptible(out, args.name, reproduce.progress_printer(sys.stderr)) as progress:
            table9.reproduce_table9(out, settings9, progress=progress)
        return 0
    duration = _duration(args, reproduce.TableSettings.duration, reproduce.FAULT_START)
    settings = reproduce.TableSettings(duration=duration, start=args.start,
                                       plant=args.plant or reproduce.TableSettings.plant,
                                       nominal=args.nominal, nominal_file=args.nominal_file,
                                       sensitivity=not args.skip_sensitivity)
    spec = reproduce.TABLES[args.name]
    print(f"{args.name}: {', '.join(spec.controllers)} on the {settings.plant} plant with the "
          f"{' and '.join(spec.gains)} gains, {duration:g} s each", flush=True)
    _make_dir(out)
    with _interruptible(out, args.name, reproduce.progress_printer(sys.stderr)) as progress:
        reproduce.reproduce_table(args.name, out, settings, progress=progress)
    return 0


def _make_dir(out: Path) -> None:
    """Made once every input is checked (nothing is written on bad input)."""
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"{out}: cannot create the output directory ({exc.strerror})") from None


@contextlib.contextmanager
def _interruptible(out: Path, name: str, show: Callable[[str, float, float], None]
                   ) -> Iterator[Callable[[str, float, float], None]]:
    """A progress callback that stops the reproduction at SIGINT/SIGTERM (between simulated
    ticks: the plant is simulated, its safe state is simply not to step it); then
    `out/metrics.json` says where it stopped and `Interrupted` goes to the CLI (130/143)."""
    where: dict[str, str | None] = {"controller": None}  # the one running when interrupted

    with catch_interrupts() as flag:
        def progress(controller: str, t: float, duration: float) -> None:
            where["controller"] = controller
            show(controller, t, duration)
            flag.check(t)

        try:
            yield progress
        except Interrupted as exc:
            sys.stderr.write("\n")
            doc = {"reproducing": name, "outcome": f"interrupted at {exc.t:.3f} s",
                   "controller": where["controller"],
                   "note": "the controllers finished before this one wrote their files"}
            (out / "metrics.json").write_text(json.dumps(doc, indent=1) + "\n")
            raise


def _duration(args: argparse.Namespace, default: float, fault_start: float) -> float:
    """--duration, or the table's default; it must reach past the fault onset."""
    duration = default if args.duration is None else args.duration
    if not fault_start < duration <= MAX_DURATION_S:  # NaN fails too
        raise InputError(f"--duration: must be in ({fault_start:g}, {MAX_DURATION_S:g}] s (the "
                         f"faults start at {fault_start:g} s), got {duration:g}")
    return duration
