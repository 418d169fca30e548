"""Command-line entry point `haptic-teleop`.

Each subcommand lives in the module of its concept and exposes
`register(subparsers)`, which adds its parser and sets `func(args) -> exit code`;
this file only assembles them and maps errors to exit codes: 0 done, 1 crash,
2 bad input (one line, no traceback).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from typing import NoReturn

from app.devices import cli as device_cli
from app.devices import hardware_cli
from app.errors import DeviceError, InputError, Interrupted
from app.reproduce import cli as reproduce_cli
from app.research import cli as research_cli
from app.session import cli as session_cli
from app.teleop import world_cli
from app.ui import cli as ui_cli

# What adds the subcommands, in the order `--help` lists them.
REGISTRARS: tuple[Callable[[argparse._SubParsersAction], None], ...] = (
    device_cli.register,
    reproduce_cli.register,
    hardware_cli.register,
    world_cli.register,
    ui_cli.register,
    session_cli.register,
    research_cli.register,
)


class OneLineErrorParser(argparse.ArgumentParser):
    """A bad option is one line too (no usage block), exit 2; subcommands inherit it."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineErrorParser(
        prog="haptic-teleop",
        description="Haptic teleoperation with a fault-tolerant Stewart-platform master device.",
    )
    parser.add_argument("--version", action="version",
                        version=f"%(prog)s {_version()}")
    parser.set_defaults(func=None)  # each subcommand sets its own
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for register in REGISTRARS:
        register(sub)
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
    if args.func is None:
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
