"""`haptic-teleop export-mjcf FILE` and `haptic-teleop device check FILE`."""

from __future__ import annotations

import argparse

from app.devices.description import DeviceDescription
from app.errors import InputError
from app.output_paths import check_output_file


def load_description(path: str | None) -> DeviceDescription:
    return DeviceDescription.default() if path is None else DeviceDescription.from_file(path)


def add_device_file_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--device-file", metavar="TOML", default=None,
                        help="device description (default: the thesis device)")


def register(sub) -> None:
    p = sub.add_parser("export-mjcf", help="write the simulated device's MJCF (open it in "
                       "MuJoCo's viewer: python -m mujoco.viewer --mjcf FILE)")
    p.add_argument("file", help="output .xml path")
    add_device_file_option(p)
    p.set_defaults(func=_export)

    p = sub.add_parser("device", help="device description tools")
    dsub = p.add_subparsers(dest="device_command", metavar="ACTION", required=True)
    c = dsub.add_parser("check", help="validate a device file and print a summary")
    c.add_argument("file")
    c.set_defaults(func=_check)


def _export(args) -> int:
    from sim.mjcf import build_mjcf

    out = check_output_file(args.file, "FILE", (".xml",))
    desc = load_description(args.device_file)
    try:
        out.write_text(build_mjcf(desc))
    except OSError as exc:
        raise InputError(f"{out}: cannot write ({exc.strerror})") from None
    print(f"wrote {out} (device {desc.name!r})")
    return 0


def _check(args) -> int:

    desc = DeviceDescription.from_file(args.file)
    geo = desc.geometry()
    lengths = geo.leg_lengths(desc.home_pose)
    print(f"{args.file}: device {desc.name!r} OK")
    print(f"  home pose [{', '.join(f'{v:g}' for v in desc.home_pose)}]; home leg lengths "
          f"{', '.join(f'{v * 1000:.1f}' for v in lengths)} mm")
    print(f"  stroke {desc.actuator.min_length * 1000:.1f}..{desc.actuator.max_length * 1000:.1f}"
          f" mm; force limit {desc.actuator.max_force:g} N (rated {desc.actuator.rated_force:g} N)")
    return 0
