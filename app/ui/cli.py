"""`haptic-teleop ui`: the browser UI on a device and a world (the default command).

    haptic-teleop [ui] [--port 8080] [--host 127.0.0.1] [--no-browser]
                  [--world NAME|FILE] [--scenario NAME|FILE] [--device sim|real|emulated ...]

A busy --port is an error (exit 2), never a quiet move to another port;
`--port 0` asks the OS for a free one, and the printed URL has it. If the
engine process dies the UI keeps serving and offers a restart; after such a
death the command exits 1 when stopped (Ctrl-C or SIGTERM), never 0.
"""

from __future__ import annotations

import argparse
import errno
import ipaddress
import signal
import socket
import sys
import threading
import time
import webbrowser

from app.devices.factory import add_device_options, calibration_warning, device_options
from app.errors import InputError

DEFAULT_PORT = 8080


def register(subparsers) -> None:
    p = subparsers.add_parser("ui", help="browser UI: drive the device and the robot (default)",
                              description=__doc__.splitlines()[0])
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help="HTTP port (default 8080; 0: any free port)")
    p.add_argument("--host", default="127.0.0.1",
                   help="address to bind (default 127.0.0.1; anything else exposes the UI)")
    p.add_argument("--no-browser", action="store_true", help="do not open a browser")
    p.add_argument("--world", default="thesis-course", help="shipped world name or world file")
    p.add_argument("--scenario", help="scenario name or file to load (its scripted operator runs)")
    p.add_argument("--foxglove", nargs="?", type=int, const=8765, default=None, metavar="PORT",
                   help="also serve the session live to Foxglove over its WebSocket protocol "
                   "(default port 8765; same host as the UI)")
    add_device_options(p)
    p.set_defaults(func=run)


def check_args(args: argparse.Namespace) -> None:
    """Bad port, host, world or scenario -> `InputError` before anything starts."""
    if not 0 <= args.port <= 65535:
        raise InputError(f"--port {args.port}: must be in 0..65535 (0: any free port)")
    try:
        ipaddress.ip_address(args.host)
    except ValueError:
        if args.host != "localhost":
            raise InputError(f"--host {args.host!r}: not an IP address") from None
    from sim.world_file import load_world

    load_world(args.world)
    if args.scenario:
        from app.session.scenario import load_scenario

        load_scenario(args.scenario)


def check_port_free(host: str, port: int, option: str = "--port") -> None:
    """`InputError` if nothing may listen on (host, port) now; port 0 always passes."""
    if port == 0:
        return
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    with socket.socket(family, socket.SOCK_STREAM) as sock:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)   # as servers bind
        try:
            sock.bind((host, port))
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                raise InputError(f"{option} {port}: already in use on {host} (another "
                                 f"program serves there; choose another {option}, or "
                                 f"{option} 0 for any free port)") from None
            raise InputError(f"{option} {port}: cannot serve on {host} "
                             f"({exc.strerror})") from None


def is_loopback(host: str) -> bool:
    return host == "localhost" or ipaddress.ip_address(host).is_loopback


def _interrupt(signum, frame) -> None:
    raise KeyboardInterrupt


def run(args: argparse.Namespace) -> int:
    from app.session.process import EngineProcess, EngineSpec
    from app.ui.app import UiApp

    check_args(args)
    check_port_free(args.host, args.port)   # before the engine starts: fail in a moment
    if args.foxglove is not None:
        if not 0 <= args.foxglove <= 65535:
            raise InputError(f"--foxglove {args.foxglove}: must be in 0..65535 (0: any free port)")
        check_port_free(args.host, args.foxglove, "--foxglove")
    warning = calibration_warning(args.device, args.calibration)
    if warning:
        print(f"haptic-teleop: warning: {warning}")
    options = device_options(args)   # bus echo and gaps included
    if args.period is not None:
        from app.devices.haptic_device import PERIOD_SIM_ONLY, check_period

        if args.device != "sim":
            raise InputError(f"--period: {PERIOD_SIM_ONLY}")
        options += (("period", check_period(args.period, "--period")),)
    spec = EngineSpec(world=args.world, device=args.device, device_options=options,
                      scenario=args.scenario)
    engine = EngineProcess(spec)
    try:
        app = UiApp(engine, host=args.host, port=args.port, foxglove_port=args.foxglove)
    except InputError:
        engine.shutdown()
        raise
    except OSError as exc:
        engine.shutdown()
        raise InputError(f"--port {args.port}: cannot serve there ({exc.strerror})") from None
    if args.port and app.port != args.port:   # taken meanwhile: viser moved to the next one
        app.close()
        raise InputError(f"--port {args.port}: already in use on {args.host} (choose another "
                         "--port, or --port 0 for any free port)")
    host = "127.0.0.1" if args.host in ("0.0.0.0", "::") else args.host
    url = f"http://{host}:{app.port}/"
    if not is_loopback(args.host):
        print(f"haptic-teleop: warning: --host {args.host} exposes the UI, and control of "
              "the device, to the network without authentication")
    print(f"haptic-teleop: UI at {url}  (Ctrl-C to stop)", flush=True)
    if app.foxglove is not None:
        print(f"haptic-teleop: Foxglove at ws://{host}:{app.foxglove.port}", flush=True)
    if not args.no_browser:
        threading.Thread(target=webbrowser.open, args=(url,), daemon=True).start()
    signal.signal(signal.SIGTERM, _interrupt)   # `kill` shuts down as cleanly as Ctrl-C
    try:
        while True:   # the UI outlives its engine (the panel offers a restart)
            time.sleep(0.2)
    except KeyboardInterrupt:
        print("\nhaptic-teleop: stopping (device to its safe state)")
    finally:
        engine.note_death()   # a death in the last frame counts too
        app.close()
    if engine.deaths:
        print(f"haptic-teleop: the engine process died {len(engine.deaths)} time(s) in this "
              f"session (last: {engine.deaths[-1]})", file=sys.stderr)
        return 1
    return 0
