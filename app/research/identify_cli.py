"""`haptic-teleop identify`: estimate the moving body's model (app.research.identify)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from app.errors import InputError

if TYPE_CHECKING:
    from app.devices.haptic_device import HapticDevice

DEFAULT_DURATION_S = 20.0


def register(sub: argparse._SubParsersAction) -> None:
    from app.devices.factory import add_device_options

    p = sub.add_parser("identify", help="estimate the moving body's mass, COM, inertia and leg "
                       "mass from a safe excitation run (use as nominal = \"estimated\")")
    add_device_options(p)
    p.add_argument("--device-file", default=None, help="device description (default: thesis)")
    p.add_argument("--out", required=True, metavar="MODEL.toml", help="model file to write")
    p.add_argument("--duration", type=float, default=DEFAULT_DURATION_S,
                   help=f"excitation length [s] (default {DEFAULT_DURATION_S:g})")
    p.add_argument("--encoder-noise", type=float, default=0.0, metavar="COUNTS",
                   help="--device sim: encoder noise std [counts] (default 0)")
    p.add_argument("--seed", type=int, default=0, help="--device sim: noise seed")
    p.set_defaults(func=cmd_identify)


def cmd_identify(args: argparse.Namespace) -> int:
    from app.devices.description import DeviceDescription
    from app.devices.factory import device_from_args
    from app.research.identify import SETTLE_S, IdentifyError, fit, record
    from sim.table import MAX_DURATION_S, MAX_SEED

    if not 2 * SETTLE_S < args.duration <= MAX_DURATION_S:  # NaN fails too
        raise InputError(f"--duration must be in ({2 * SETTLE_S:g}, {MAX_DURATION_S:g}] s (the "
                         f"first {SETTLE_S:g} s settle), got {args.duration:g}")
    if not 0 <= args.seed <= MAX_SEED:
        raise InputError(f"--seed: must be an integer in [0, {MAX_SEED}], got {args.seed}")
    if args.encoder_noise < 0:
        raise InputError(f"--encoder-noise must be >= 0 counts, got {args.encoder_noise:g}")
    out = Path(args.out)
    if out.is_dir():
        raise InputError(f"--out {out}: is a directory; give the model file's name")
    if not out.parent.is_dir():
        raise InputError(f"--out {out}: directory {out.parent} does not exist")
    desc = (DeviceDescription.from_file(args.device_file) if args.device_file
            else DeviceDescription.default())
    device: HapticDevice
    if args.device == "sim":
        from app.devices.simulated import SimulatedDevice

        device = SimulatedDevice(desc, seed=args.seed, ft_noise=False,
                                 leg_noise_counts=args.encoder_noise)
    else:
        device = device_from_args(args, desc, seed=args.seed)
    print(f"identify: {args.duration:g} s of excitation on the {args.device} device",
          file=sys.stderr)
    try:
        rec = record(device, desc, args.duration)
    except IdentifyError as exc:
        print(f"haptic-teleop: identify: {exc}; nothing written", file=sys.stderr)
        return 1
    finally:
        device.forces_off()
        device.close()
    model = fit(desc.geometry(), rec)
    out.write_text(model.to_toml())
    print(f"mass {model.mass:.4f} +- {model.mass_std:.2g} kg; COM "
          + ", ".join(f"{1000 * c:.2f}" for c in model.com) + " mm (+- "
          + ", ".join(f"{1000 * s:.2g}" for s in model.com_std) + "); inertia about the COM "
          + ", ".join(f"{v:.3g}" for v in model.inertia[:3]) + " kg m^2 (+- "
          + ", ".join(f"{v:.2g}" for v in model.inertia_std[:3]) + f"); leg mass "
          f"{model.leg_mass:.4f} +- {model.leg_mass_std:.2g} kg; fit residual "
          f"{model.residual_rms_n:.3g} N RMS over {model.samples} samples")
    print(f"wrote {out} (use: nominal = \"estimated\", nominal_file = \"{out}\")")
    return 0
