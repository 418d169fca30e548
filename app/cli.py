"""Command-line entry point `haptic-teleop`.

Each subcommand lives in the module of its concept and exposes
`register(subparsers)`; this file only assembles them and maps errors to exit
codes: 0 done, 1 crash, 2 bad input (one line, no traceback).
"""

from __future__ import annotations

import argparse
import importlib
import sys

from app.errors import DeviceError, InputError, Interrupted

# Modules that add subcommands, in the order `--help` lists them.
COMMAND_MODULES = [
    "app.devices.cli",
    "app.reproduce.cli",
    "app.devices.hardware_cli",
    "app.teleop.world_cli",
    "app.ui.cli",
    "app.session.cli",
    "app.research.cli",
]

class OneLineErrorParser(argparse.ArgumentParser):
    """A bad option is one line too (no usage block), exit 2; subcommands inherit it."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(
        prog="haptic-teleop",
        description="Haptic teleoperation with a fault-tolerant Stewart-platform master device.",
    )
    parser.add_argument("--version", action="version",
                        version=f"%(prog)s {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def _version() -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("haptic-teleop")
    except PackageNotFoundError:  # a checkout that was never installed
        return "unknown"


def _bare_ui(argv: list[str]) -> bool:
    """No subcommand: `haptic-teleop [--port P] ...` is `haptic-teleop ui [--port P] ...`."""
    return not argv or (argv[0].startswith("-") and argv[0] not in ("-h", "--help", "--version"))


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    parser = build_parser()
    if _bare_ui(argv):
        argv = ["ui", *argv]
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except InputError as exc:  # drivers' DriverInputError included
        print(f"haptic-teleop: error: {exc}", file=sys.stderr)
        return 2
    except DeviceError as exc:  # a device that fails to start or dies: not bad input
        print(f"haptic-teleop: device error: {exc}", file=sys.stderr)
        return 1
    except Interrupted as exc:  # the command kept what it had recorded
        print(f"haptic-teleop: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # output piped into `head` and the like: not an error
        sys.stderr.close()
        return 0


if __name__ == "__main__":
    sys.exit(main())
