"""`haptic-teleop hw ...`: tools for the real device (six MightyZap 12Lf, one RFT80-6A01).

    hw scan --actuators PORT [--baud N] [--ids 0-253] [--echo auto|on|off] [--json]
        ID, position [counts] and voltage [V] of every actuator that answers, and the
        control rate the bus allows with them (baud, gaps, turnaround).
    hw doctor --actuators PORT --ft PORT [--ids 1-6] [--calibration FILE] [--json]
        The bring-up report: ports, echo, each actuator, the sensor, bus timing, the
        calibration; one ok/warn/fail line each with its fix (`app.devices.hardware_doctor`).
    hw sensor --ft PORT [--baud N] [--samples N] [--json]
        The sensor's model name, serial number, firmware, settings and a few readings.
    hw emulate [--plant mujoco|servo] [--ids 1-6] [--echo] [--min-gap-ms MS] [--device-file TOML]
        Start the MightyZap-bus and RFT80 emulators on pseudo-terminals, print their
        paths, run until Ctrl-C (point `--actuators` / `--ft` of other commands at them).
        --echo: the bus echoes every byte (an RS-485 adapter that hears itself);
        --min-gap-ms: a strict bus that drops packets sent sooner after the last one.
    hw calibrate --actuators PORT --out FILE [--ids 1-6] [--device-file TOML]
        Drive all legs together to the short, then the long stroke end (the platform
        moves straight down, then up: keep hands off), read the counts at each end,
        and write the calibration file.

Calibration file (TOML; read back by `app.devices.hardware_calibration.read_calibration`):

    format = "haptic-teleop/actuator-calibration/1"
    device = "thesis-stewart"      # device description it was made for
    port = "/dev/ttyUSB0"          # where it was measured (information only)

    [[actuator]]                   # one per leg, thesis order
    leg = 1                        # leg number 1..6
    id = 1                         # MightyZap ID on the bus
    counts_min = 3                 # present position at the short stroke end
    counts_max = 4091              # present position at the long stroke end
    length_min = 0.224535          # pin-to-pin length at counts_min [m]
    length_max = 0.315035          # pin-to-pin length at counts_max [m]

Every bus command takes `--echo auto|on|off` (default auto: detected at open) and
the timing profile `--write-gap-ms`, `--read-gap-ms`, `--turnaround-ms` (default the
manual's 5 ms, 10 ms and 1 ms).

The lengths are the device description's stroke ends (mid-stroke length ∓ stroke/2);
counts <-> length is linear between the two points. A device failure (no reply, a
vanished port) prints one line and exits 1; bad input (a missing port) exits 2.
"""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
import time
from typing import Any

from app.devices.cli import add_device_file_option, load_description
from app.devices.factory import add_bus_options, hardware_config
from app.devices.hardware_calibration import write_calibration
from app.errors import InputError
from drivers import ir_protocol as ir
from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS_TEXT, SENSOR_BAUD
from drivers.bus_timing import CycleSpec, cycle_timing
from drivers.calibration import LegCalibration
from drivers.errors import DriverError
from drivers.mightyzap import MightyZapBus
from drivers.mightyzap_model import MAX_POSITION
from drivers.rft import RftSensor


def register(sub) -> None:
    p = sub.add_parser("hw", help="real-device tools: scan, doctor, sensor, emulate, calibrate")
    hw = p.add_subparsers(dest="hw_command", metavar="ACTION", required=True)

    s = hw.add_parser("scan", help="list the MightyZap actuators on a bus")
    _bus_options(s, ids="0-253")
    s.add_argument("--json", action="store_true", help="print JSON instead of a table")
    s.set_defaults(func=_scan)

    s = hw.add_parser("sensor", help="identity and a few readings of the RFT sensor")
    s.add_argument("--ft", required=True, metavar="PORT", help="sensor serial port")
    s.add_argument("--baud", type=int, default=SENSOR_BAUD,
                   help=f"sensor baud (default {SENSOR_BAUD})")
    s.add_argument("--samples", type=_positive_int, default=5, help="readings to print")
    s.add_argument("--json", action="store_true")
    s.set_defaults(func=_sensor)

    s = hw.add_parser("emulate", help="run the device emulators on pseudo-terminals")
    s.add_argument("--plant", choices=("mujoco", "servo"), default="mujoco",
                   help="mujoco: the simulated Stewart device; servo: legs only, fast")
    s.add_argument("--ids", type=_id_list, default=_id_list(ACTUATOR_IDS_TEXT),
                   help=f"actuator IDs (default {ACTUATOR_IDS_TEXT})")
    s.add_argument("--wire-time", action="store_true",
                   help="delay each packet by its time on a real wire at the baud rate")
    s.add_argument("--echo", action="store_true",
                   help="echo every byte back, as an RS-485 adapter that hears itself")
    s.add_argument("--min-gap-ms", type=float, default=0.0, metavar="MS",
                   help="strict bus: drop a packet sent sooner than this after the last")
    add_device_file_option(s)
    s.set_defaults(func=_emulate)

    s = hw.add_parser("calibrate", help="measure counts at both stroke ends, write a file")
    _bus_options(s, ids=ACTUATOR_IDS_TEXT)
    s.add_argument("--out", required=True, metavar="FILE", help="calibration TOML to write")
    s.add_argument("--speed", type=int, default=200, help="goal speed 1..1023 (default 200)")
    s.add_argument("--current", type=int, default=400, help="goal current [mA] (default 400)")
    s.add_argument("--settle-timeout", type=float, default=15.0, metavar="S")
    add_device_file_option(s)
    s.set_defaults(func=_calibrate)

    from app.devices import hardware_doctor as hw_doctor

    hw_doctor.register(hw)


def _bus_options(p: argparse.ArgumentParser, ids: str) -> None:
    p.add_argument("--actuators", required=True, metavar="PORT", help="RS-485 serial port")
    p.add_argument("--baud", type=int, default=ACTUATOR_BAUD,
                   help=f"actuator bus baud (default {ACTUATOR_BAUD})")
    p.add_argument("--ids", type=_id_list, default=_id_list(ids), help=f"IDs (default {ids})")
    p.add_argument("--timeout", type=float, default=0.02, metavar="S",
                   help="reply timeout per request [s]")
    add_bus_options(p)


def open_bus(args, timeout_s: float, retries: int) -> MightyZapBus:
    """The bus the `_bus_options` name: port, baud, echo and timing profile."""
    if not 0 < timeout_s <= 10:
        raise InputError(f"--timeout {timeout_s:g}: must be in (0, 10] s")
    config = hardware_config(args.baud, args.echo, args.write_gap_ms, args.read_gap_ms,
                             args.turnaround_ms)
    return MightyZapBus(args.actuators, args.baud, timeout_s=timeout_s, retries=retries,
                        echo=args.echo, profile=config.profile)


def control_rate(bus: MightyZapBus, n_actuators: int):
    """The hardware backend's cycle (goal positions and currents, a load each) on `bus`."""
    return cycle_timing(bus.port.baud, spec=CycleSpec(n_actuators=n_actuators,
                                                      write_goal_current=True,
                                                      profile=bus.profile))


def _positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} must be >= 1")
    return value


def _id_list(text: str) -> list[int]:
    """'1-6' or '1,3,5' or '0-3,7' -> IDs 0..253."""
    ids: list[int] = []
    try:
        for part in text.split(","):
            lo, _, hi = part.partition("-")
            ids += range(int(lo), int(hi or lo) + 1)
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad ID list {text!r} (e.g. 1-6 or 1,2,5)") from None
    if not ids or min(ids) < 0 or max(ids) > ir.MAX_ID:
        raise argparse.ArgumentTypeError(f"IDs {text!r} must be within 0..{ir.MAX_ID}")
    return ids


def _device_failure(exc: DriverError) -> int:
    print(f"haptic-teleop: hw: device error: {exc}", file=sys.stderr)
    return 1


def _scan(args) -> int:
    bus = open_bus(args, args.timeout, retries=0)
    try:
        rows = []
        for device_id in bus.scan(args.ids):
            status = bus.status(device_id)  # known: the scan heard its reply
            rows.append({"id": device_id, "position": bus.present_position(device_id),
                         "voltage": bus.present_voltage(device_id),
                         "overload": status is not None and status.overload,
                         "voltage_error": status is not None and status.voltage_error})
    except DriverError as exc:
        return _device_failure(exc)
    finally:
        bus.close()
    cycle = control_rate(bus, max(len(rows), 1))
    p = bus.profile
    if args.json:
        print(json.dumps({"port": args.actuators, "baud": args.baud, "echo": bus.echo_on,
                          "actuators": rows, "cycle_ms": round(cycle.cycle_s * 1e3, 2),
                          "rate_hz": round(cycle.max_rate_hz, 2),
                          "write_gap_ms": p.write_gap_s * 1e3, "read_gap_ms": p.read_gap_s * 1e3,
                          "turnaround_ms": p.turnaround_s * 1e3}))
        return 0
    echo = "echo on" if bus.echo_on else "no echo"
    print(f"{len(rows)} actuator(s) on {args.actuators} at {args.baud} bps ({echo})")
    if rows:
        print(f"{'ID':>4} {'position':>9} {'voltage':>8}  errors")
    for r in rows:
        errors = ", ".join(k for k in ("overload", "voltage_error") if r[k]) or "-"
        print(f"{r['id']:>4} {r['position']:>9} {r['voltage']:>7.1f}V  {errors}")
    print(f"control rate with {max(len(rows), 1)}: {cycle.max_rate_hz:.1f} Hz "
          f"({cycle.cycle_s * 1e3:.1f} ms a cycle; gaps {p.write_gap_s * 1e3:g} ms after a "
          f"write, {p.read_gap_s * 1e3:g} ms after a read, turnaround {p.turnaround_s * 1e3:g} ms)")
    return 0


def _sensor(args) -> int:
    sensor = RftSensor(args.ft, args.baud, timeout_s=0.2)
    try:
        info = {"model": sensor.read_model_name(), "serial": sensor.read_serial_number(),
                "firmware": sensor.read_firmware_version(),
                "baud": sensor.read_baud().current_bps, "filter_hz": sensor.read_filter(),
                "rate_hz": sensor.read_output_rate()}
        readings: list[dict[str, list[Any]]] = []
        for _ in range(args.samples):
            sample = sensor.read_once()
            readings.append({"wrench": [round(float(v), 4) for v in sample.wrench],
                             "overload": list(sample.overload)})
    except DriverError as exc:
        return _device_failure(exc)
    finally:
        sensor.close()
    if args.json:
        print(json.dumps({"port": args.ft, **info, "readings": readings}))
        return 0
    print(f"{info['model']} serial {info['serial']} firmware {info['firmware']} on {args.ft}")
    filt = "off" if info["filter_hz"] is None else f"{info['filter_hz']} Hz low-pass"
    print(f"  {info['baud']} bps, output {info['rate_hz']} Hz, filter {filt}")
    print("  fx [N]   fy [N]   fz [N]  tx [Nm]  ty [Nm]  tz [Nm]")
    for r in readings:
        mark = "  OVERLOAD" if any(r["overload"]) else ""
        print(" " + " ".join(f"{v:8.3f}" for v in r["wrench"]) + mark)
    return 0


def _emulate(args, stop: threading.Event | None = None) -> int:
    from drivers.emulators.hardware import EmulatedHardware
    from drivers.emulators.plant import ServoPlant

    desc = load_description(args.device_file)
    if not 0.0 <= args.min_gap_ms <= 1000.0:
        raise InputError(f"--min-gap-ms {args.min_gap_ms:g}: must be in 0..1000")
    bus = dict(wire_time=args.wire_time, echo=args.echo, min_gap_s=args.min_gap_ms / 1e3)
    if args.plant == "mujoco":
        hw = EmulatedHardware.for_device(desc, ids=args.ids, **bus)
    else:
        act = desc.actuator
        truths = [LegCalibration.nominal(leg, i, act.min_length, act.max_length)
                  for leg, i in enumerate(args.ids)]
        hw = EmulatedHardware(ServoPlant(len(args.ids), act.min_length, act.max_length),
                              ids=args.ids, truths=truths, **bus)
    stop = stop or threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: stop.set())
    with hw:
        extras = "".join([", echoing" if args.echo else "",
                          f", min gap {args.min_gap_ms:g} ms" if args.min_gap_ms else ""])
        print(f"actuators {hw.actuator_port} (MightyZap IDs {_ranges(args.ids)}, {hw.bus.baud} bps"
              f"{extras})")
        print(f"sensor    {hw.sensor_port} (RFT80-6A01, {hw.sensor.baud} bps)")
        print("emulating; Ctrl-C to stop", flush=True)
        try:
            while not stop.wait(0.2):
                if hw.error is not None:
                    print(f"haptic-teleop: hw: emulator failed: {hw.error}", file=sys.stderr)
                    return 1
        except KeyboardInterrupt:
            pass
    return 0


def _ranges(ids: list[int]) -> str:
    return f"{ids[0]}-{ids[-1]}" if ids == list(range(ids[0], ids[-1] + 1)) else \
        ",".join(map(str, ids))


def _calibrate(args) -> int:
    desc = load_description(args.device_file)
    if not 1 <= args.speed <= 1023:
        raise InputError(f"--speed {args.speed}: must be 1..1023")
    if not 100 <= args.current <= 1600:
        raise InputError(f"--current {args.current}: must be 100..1600 mA")
    if len(args.ids) != 6:
        raise InputError(f"--ids: a Stewart device has 6 actuators, got {len(args.ids)}")
    bus = open_bus(args, max(args.timeout, 0.05), retries=2)
    try:
        for device_id in args.ids:
            bus.ping(device_id)
        for device_id in args.ids:
            bus.set_goal_speed(device_id, args.speed)
            bus.set_goal_current(device_id, args.current)
        low = _drive_and_read(bus, args.ids, 0, args.settle_timeout)
        high = _drive_and_read(bus, args.ids, MAX_POSITION, args.settle_timeout)
        bus.sync_goal_positions({i: MAX_POSITION // 2 for i in args.ids})
    except DriverError as exc:
        return _device_failure(exc)
    finally:
        bus.close()
    act = desc.actuator
    try:
        legs = [LegCalibration(leg, i, low[leg], high[leg], act.min_length, act.max_length)
                for leg, i in enumerate(args.ids)]
    except ValueError as exc:
        raise InputError(f"{args.actuators}: calibration failed: {exc}") from None
    write_calibration(args.out, legs, desc.name, args.actuators)
    print(f"wrote {args.out}: " + "; ".join(
        f"ID {c.device_id} {c.counts_min}..{c.counts_max}" for c in legs))
    return 0


def _drive_and_read(bus: MightyZapBus, ids: list[int], goal: int, timeout_s: float) -> list[int]:
    """All legs to `goal` together; the positions once every leg stopped moving."""
    bus.sync_goal_positions({i: goal for i in ids})
    deadline = time.monotonic() + timeout_s
    previous = None
    while time.monotonic() < deadline:
        time.sleep(0.1)
        positions = bus.present_positions(ids)
        if positions == previous and not any(bus.is_moving(i) for i in ids):
            return positions
        previous = positions
    raise DriverError(f"MightyZap IDs {_ranges(ids)} on {bus.port.path}: still moving "
                      f"{timeout_s:g} s after goal position {goal}")
