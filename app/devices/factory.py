"""Open a `HapticDevice` by kind: the simulated, the real or the emulated hardware device.

    open_device("sim", desc, seed=1)
    open_device("real", desc, actuators_port="/dev/ttyUSB0", ft_port="/dev/ttyUSB1",
                calibration="calib.toml")
    open_device("emulated", desc)        # the real driver stack against pty emulators

`add_device_options` adds `--device`, `--actuators`, `--ft`, `--baud`,
`--echo`, `--calibration` and the bus timing profile (`--write-gap-ms`,
`--read-gap-ms`, `--turnaround-ms`) to a command; `device_from_args` opens
what they name.
Without a calibration file the hardware uses the nominal counts map over the
description's stroke; `calibration_warning` gives the CLI the line to print.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import TYPE_CHECKING

from app.devices.description import DeviceDescription
from app.devices.haptic_device import DEFAULT_PERIOD_S, PERIOD_SIM_ONLY, HapticDevice
from app.errors import InputError
from drivers.bus_defaults import ACTUATOR_BAUD
from drivers.mightyzap import ECHO_MODES

if TYPE_CHECKING:  # imported where used: the simulated device needs neither
    from app.devices.hardware_config import HardwareConfig
    from drivers.calibration import LegCalibration

DEVICE_KINDS = ("sim", "real", "emulated")


def open_device(kind: str, desc: DeviceDescription, *, seed: int = 0,
                period: float | None = None, actuators_port: str | None = None,
                ft_port: str | None = None,
                baud: int = ACTUATOR_BAUD, calibration: str | Path | None = None,
                echo: str = "auto", write_gap_ms: float | None = None,
                read_gap_ms: float | None = None, turnaround_ms: float | None = None
                ) -> HapticDevice:
    """The device of `kind` ("sim", "real" or "emulated"); bad input is an `InputError`.

    `echo` (auto, on, off) and the gaps [ms] (None = the manual's) are the hardware's
    bus settings; on "emulated", `echo="on"` also makes the bus emulator echo."""
    if kind == "sim":
        from app.devices.simulated import SimulatedDevice

        return SimulatedDevice(desc, seed=seed, period=period or DEFAULT_PERIOD_S)
    if period is not None:
        raise InputError(f"period {period:g} s: {PERIOD_SIM_ONLY}")
    if kind not in DEVICE_KINDS:
        raise InputError(f"device {kind!r}: expected one of {', '.join(DEVICE_KINDS)}")
    from app.devices.hardware import HardwareDevice

    config = hardware_config(baud, echo, write_gap_ms, read_gap_ms, turnaround_ms)
    legs = _calibration(calibration, desc)
    if kind == "emulated":
        from app.devices.emulated import EmulatedHardwareDevice

        return EmulatedHardwareDevice(desc, seed=seed, config=config, calibration=legs)
    if not actuators_port:
        raise InputError("--device real needs --actuators PORT (the MightyZap RS-485 port)")
    if not ft_port:
        raise InputError("--device real needs --ft PORT (the RFT80 sensor port)")
    return HardwareDevice(desc, actuators_port, ft_port, config, legs)


def hardware_config(baud: int = ACTUATOR_BAUD, echo: str = "auto",
                    write_gap_ms: float | None = None, read_gap_ms: float | None = None,
                    turnaround_ms: float | None = None) -> HardwareConfig:
    """A `HardwareConfig` from user-facing bus settings (gaps in ms; None = default)."""
    from app.devices.hardware_config import HardwareConfig

    if baud <= 0:
        raise InputError(f"--baud {baud}: must be > 0")
    given = {"write_gap_s": write_gap_ms, "read_gap_s": read_gap_ms,
             "turnaround_s": turnaround_ms}
    for key, value in given.items():
        if value is not None and not 0.0 <= value <= 1000.0:
            raise InputError(f"{key[:-2]}_ms {value:g}: must be in 0..1000 ms")
    d = HardwareConfig()

    def seconds(ms: float | None, default_s: float) -> float:
        return default_s if ms is None else ms / 1e3

    return HardwareConfig(bus_baud=baud, echo=echo,
                          write_gap_s=seconds(write_gap_ms, d.write_gap_s),
                          read_gap_s=seconds(read_gap_ms, d.read_gap_s),
                          turnaround_s=seconds(turnaround_ms, d.turnaround_s))


def _calibration(path: str | Path | None, desc: DeviceDescription
                 ) -> tuple[LegCalibration, ...] | None:
    if path is None:
        return None
    from app.devices.hardware_calibration import read_calibration

    act = desc.actuator
    legs = read_calibration(path, (act.min_length, act.max_length))
    if len(legs) != 6:
        raise InputError(f"{path}: {len(legs)} actuators; a Stewart device has 6")
    return legs


def calibration_warning(kind: str, calibration: str | Path | None) -> str | None:
    """The warning a CLI prints when hardware runs on the nominal counts map."""
    if kind in ("real", "emulated") and calibration is None:
        return ("no --calibration file: using the nominal counts map over the stroke "
                "(run `haptic-teleop hw calibrate` for this device's actuators)")
    return None


def add_device_options(parser: argparse.ArgumentParser) -> None:
    """`--device {sim,real,emulated}`, `--actuators`, `--ft`, `--baud`, `--calibration`."""
    g = parser.add_argument_group("device")
    g.add_argument("--device", choices=DEVICE_KINDS, default="sim",
                   help="sim: MuJoCo; real: the hardware on --actuators/--ft; "
                        "emulated: the hardware stack against built-in emulators")
    g.add_argument("--actuators", metavar="PORT", help="MightyZap RS-485 port (--device real)")
    g.add_argument("--ft", metavar="PORT", help="RFT80 F/T sensor port (--device real)")
    g.add_argument("--baud", type=int, default=ACTUATOR_BAUD,
                   help=f"actuator bus baud rate (default {ACTUATOR_BAUD})")
    g.add_argument("--calibration", metavar="FILE",
                   help="actuator calibration TOML from `hw calibrate` (default: nominal map)")
    g.add_argument("--period", type=float, metavar="S",
                   help="control period of the simulated device [s] (default 0.001; 0.0002 "
                        "for 5 kHz)")
    add_bus_options(g)


def add_bus_options(parser) -> None:
    """`--echo auto|on|off` and the bus timing profile [ms] (default: the manual's gaps)."""
    parser.add_argument("--echo", choices=ECHO_MODES, default="auto",
                        help="RS-485 adapter echo: auto detects it at open (default auto)")
    parser.add_argument("--write-gap-ms", type=float, metavar="MS",
                        help="bus quiet time after a write (default 5, the manual's)")
    parser.add_argument("--read-gap-ms", type=float, metavar="MS",
                        help="bus quiet time after a reply (default 10, the manual's)")
    parser.add_argument("--turnaround-ms", type=float, metavar="MS",
                        help="reply turnaround per exchange in the rate budget (default 1)")


def device_from_args(args: argparse.Namespace, desc: DeviceDescription,
                     seed: int = 0) -> HapticDevice:
    """The device the `add_device_options` options name."""
    return open_device(args.device, desc, seed=seed, actuators_port=args.actuators,
                       ft_port=args.ft, baud=args.baud, calibration=args.calibration,
                       **bus_settings(args))


def device_options(args: argparse.Namespace) -> tuple[tuple[str, object], ...]:
    """Every `open_device` keyword the `add_device_options` options give (for a device
    opened in another process, e.g. the UI's engine); empty for the simulated device."""
    if args.device == "sim":
        return ()
    return (("actuators_port", args.actuators), ("ft_port", args.ft), ("baud", args.baud),
            ("calibration", args.calibration), *bus_settings(args).items())


def bus_settings(args: argparse.Namespace) -> dict:
    """`open_device` keywords of the `add_bus_options` options."""
    return dict(echo=args.echo, write_gap_ms=args.write_gap_ms, read_gap_ms=args.read_gap_ms,
                turnaround_ms=args.turnaround_ms)
