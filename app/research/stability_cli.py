"""`haptic-teleop analyze`: stability of the sampled loop for a gain set (research.stability)."""

from __future__ import annotations

import argparse
import json

from app.errors import InputError

DEFAULT_PERIOD = 0.001  # [s], the device's 1 kHz control loop


def register(sub: argparse._SubParsersAction) -> None:
    from app.model.dynamics import NOMINAL_MODELS
    from app.research.stability import SUPPORTED

    p = sub.add_parser("analyze", help="stability of the sampled control loop, linearized near "
                       "the sliding surface, per axis")
    p.add_argument("--controller", choices=tuple(SUPPORTED), default=None,
                   help="default: proposed (or the overrides file's controller)")
    p.add_argument("--preset", default=None, help="gain preset (default: simulation)")
    p.add_argument("--overrides", metavar="FILE", default=None,
                   help="gain overrides: [controller.overrides] (e.g. best_gains.toml)")
    p.add_argument("--nominal", choices=NOMINAL_MODELS, default="identified",
                   help="the controller's nominal model (sets the model-to-plant inertia ratio)")
    p.add_argument("--nominal-file", default=None, help='model file for --nominal estimated')
    p.add_argument("--device-file", default=None, help="device description (default: thesis)")
    p.add_argument("--effectiveness", type=float, default=1.0,
                   help="actuator effectiveness 1 - rho (default 1: no fault)")
    p.add_argument("--period", type=float, default=DEFAULT_PERIOD, help="control period [s]")
    p.add_argument("--json", action="store_true", help='print {"stable", "margin", "axes"}')
    p.set_defaults(func=cmd_analyze)


def cmd_analyze(args: argparse.Namespace) -> int:
    from app.control.gains import GAIN_PRESETS, GainsError
    from app.devices.description import DeviceDescription
    from app.research.overrides_file import load_overrides
    from app.research.stability import SUPPORTED, analyze, decay_rate, inertia_ratios

    if not args.period > 0:
        raise InputError(f"--period must be > 0 s, got {args.period:g}")
    if not 0 < args.effectiveness <= 1:
        raise InputError(f"--effectiveness must be in (0, 1], got {args.effectiveness:g}")
    overrides, meta = load_overrides(args.overrides) if args.overrides else ({}, {})
    controller = args.controller or meta.get("name", "proposed")
    if controller not in SUPPORTED:
        raise InputError(f"{args.overrides}: controller.name: the analysis covers "
                         f"{', '.join(SUPPORTED)}, not {controller!r}")
    preset = args.preset or meta.get("preset", "simulation")
    if preset not in GAIN_PRESETS:
        raise InputError(f"--preset: unknown preset {preset!r}; known: {', '.join(GAIN_PRESETS)}")
    try:
        gains = GAIN_PRESETS[preset].replace(**overrides)
    except GainsError as exc:
        raise InputError(f"{args.overrides}: {exc}") from None
    desc = (DeviceDescription.from_file(args.device_file) if args.device_file
            else DeviceDescription.default())
    kappas = inertia_ratios(desc, args.nominal, args.nominal_file, args.effectiveness)
    result = analyze(controller, gains, args.period, kappas)
    if args.json:
        print(json.dumps(result.to_json()))
        return 0
    print(f"{controller}, preset {preset}"
          + (f" + {len(overrides)} override(s)" if overrides else "")
          + f", nominal {args.nominal}, period {args.period * 1000:g} ms, effectiveness "
          f"{args.effectiveness:g}")
    print(f"{'axis':6s} {'kappa':>7s} {'pole radius':>12s} {'margin':>9s} {'decay [1/s]':>12s}")
    for axis, a in result.axes.items():
        rate = decay_rate(a.radius, args.period)
        print(f"{axis:6s} {a.kappa:7.3f} {a.radius:12.6f} {a.margin:9.5f} {rate:12.3f}")
    verdict = "STABLE" if result.stable else "UNSTABLE"
    print(f"verdict: {verdict}, margin {result.margin:.5f} (slowest mode "
          f"{result.decay_rate_per_s:+.3f} 1/s)")
    if result.near_boundary:
        print("warning: this gain set is near the stability boundary (slowest mode within "
              "1/s of neutral): the linearized verdict is not reliable there")
    return 0
