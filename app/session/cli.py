"""Session commands: `run SCENARIO --out DIR`, `scenarios`, `playback DIR`."""

from __future__ import annotations

from pathlib import Path

from app.errors import InputError
from app.output_paths import check_output_dir


def register(sub) -> None:
    p = sub.add_parser("run", help="run a scenario headless (as fast as possible) and write "
                       "metrics, time series, plots and a .viser recording")
    p.add_argument("scenario", help="scenario file, or a shipped scenario's name "
                   "(haptic-teleop scenarios)")
    p.add_argument("--out", metavar="DIR", required=True, help="output directory")
    p.add_argument("--seed", type=int, default=None, help="override [run] seed")
    p.add_argument("--duration", type=float, default=None, metavar="S",
                   help="override [run] duration [s]")
    p.add_argument("--period", type=float, default=None, metavar="S",
                   help="override [device] period: the control period [s] of the simulated "
                        "device (default 0.001; 0.0002 for 5 kHz)")
    p.add_argument("--no-viser", action="store_true", help="skip the .viser recording")
    p.add_argument("--mcap", action="store_true",
                   help="also write session.mcap (Foxglove schemas; see the README)")
    p.set_defaults(func=_run)

    p = sub.add_parser("scenarios", help="list the shipped scenarios")
    p.set_defaults(func=_list)

    p = sub.add_parser("playback", help="serve a run's session.viser for the browser")
    p.add_argument("dir", help="a run's output directory (with session.viser)")
    p.add_argument("--port", type=int, default=8081)
    p.set_defaults(func=_playback)


def _run(args) -> int:
    from app.session.headless import run_scenario
    from app.session.progress import ProgressBar
    from app.session.scenario import (
        MAX_DURATION_S,
        MAX_SEED,
        MIN_DURATION_S,
        load_scenario,
        with_overrides,
    )

    out = check_output_dir(args.out)
    scenario = load_scenario(args.scenario)
    changes = {}
    if args.seed is not None:
        if not 0 <= args.seed <= MAX_SEED:
            raise InputError(f"--seed: must be an integer in [0, {MAX_SEED}], got {args.seed}")
        changes["seed"] = args.seed
    if args.duration is not None:
        if not MIN_DURATION_S <= args.duration <= MAX_DURATION_S:  # NaN fails too
            raise InputError(f"--duration: must be in [{MIN_DURATION_S:g}, {MAX_DURATION_S:g}] "
                             f"s, got {args.duration:g}")
        changes["duration"] = args.duration
    if args.period is not None:
        from app.devices.haptic_device import check_period

        changes["device"] = _with_period(scenario, check_period(args.period, "--period"))
    if args.no_viser:
        changes["record_viser"] = False
    if args.mcap:
        changes["record_mcap"] = True
    scenario = with_overrides(scenario, **changes)
    print(f"{scenario.name}: {scenario.haptic.controller}, faults "
          f"{scenario.haptic.faults.name}, world {scenario.world}, operator "
          f"{scenario.operator.type}, up to {scenario.duration:g} s",
          flush=True)
    bar = ProgressBar()
    try:
        metrics = run_scenario(scenario, out, progress=bar.update).metrics
    finally:
        bar.close()
    done = "reached the goal" if metrics["completed"] else "did not reach the goal"
    print(f"{done} in {metrics['duration_s']:.1f} s; collisions {metrics['collisions']}; "
          f"min clearance {metrics['min_clearance_m'] or float('nan'):.3f} m; "
          f"realtime factor {metrics['realtime_factor']:.1f}; outcome {metrics['outcome']}")
    print(f"wrote {out}/metrics.json, timeseries.csv, operator.npz, teleop.png, path.png"
          + (", session.viser" if scenario.record_viser else "")
          + (", session.mcap" if scenario.record_mcap else ""))
    return 0


def _list(args) -> int:
    from app.session.scenario import load_scenario, shipped_scenarios

    for name in shipped_scenarios():
        s = load_scenario(name)
        print(f"{name:28s} {s.haptic.controller:18s} faults {s.haptic.faults.name:10s} "
              f"world {s.world:16s} operator {s.operator.type}")
    return 0


def _playback(args) -> int:
    """Serve viser's client and the recording: open the printed URL to play it."""
    from app.session.playback import serve

    return serve(Path(args.dir), args.port)


def _with_period(scenario, period: float):
    """The scenario's device choice with the control period [s] given on the command line."""
    import dataclasses

    from app.devices.haptic_device import PERIOD_SIM_ONLY
    from app.errors import InputError

    if scenario.device.backend != "sim":
        raise InputError(f"--period: {PERIOD_SIM_ONLY} (the scenario uses "
                         f"{scenario.device.backend!r})")
    return dataclasses.replace(scenario.device, period=period)
