"""`haptic-teleop hw doctor`: the bring-up report a lab runs on day one.

    hw doctor --actuators PORT --ft PORT [--baud BPS] [--ft-baud BPS] [--ids 1-6]
              [--calibration FILE] [--echo auto|on|off] [gap options] [--noise-s 2] [--json]

One line per check, `ok`, `warn` or `fail`, with the fix in one sentence:

- the ports: present, readable and writable by this user, not held by another program;
- the echo of the RS-485 adapter (a request read back before the reply);
- the baud rate (if no actuator answers, the other baud codes are tried);
- each actuator ID: firmware, voltage, error bits, stroke limits, feedback mode (the
  12Lf has no temperature register);
- the bus timing: the round trip per packet (its turnaround beyond the wire time), the
  shortest write/read gap without a lost packet (tried from 10 ms down to 0, on a
  harmless register: LED), the control rate of the configured and the suggested gaps;
- the calibration file against the actuators' present positions;
- the sensor: model, firmware, output rate and filter (left as they are: they live in
  its EEPROM), overload counts, frame rate and noise over `--noise-s` at rest.

Exit code 0 when nothing fails (warnings allowed), 1 when a check fails, 2 on bad
arguments. Nothing moves: the doctor only reads, and writes the LED register.
"""

from __future__ import annotations

import json
import os
import statistics
import time
from dataclasses import asdict, dataclass

import numpy as np
import serial

from app.devices.cli import add_device_file_option, load_description
from app.devices.factory import add_bus_options, hardware_config
from app.devices.hardware_calibration import read_calibration
from app.errors import InputError
from drivers import ir_protocol as ir
from drivers import rft_protocol as rp
from drivers.bus_defaults import ACTUATOR_BAUD, ACTUATOR_IDS_TEXT, SENSOR_BAUD
from drivers.bus_timing import (
    BITS_PER_BYTE,
    DEFAULT_READ_GAP_S,
    DEFAULT_WRITE_GAP_S,
    BusProfile,
    CycleSpec,
    cycle_timing,
)
from drivers.errors import DriverError, DriverTimeout
from drivers.mightyzap import MightyZapBus
from drivers.rft import RftSensor

GAP_STEPS_MS = (10.0, 5.0, 2.0, 1.0, 0.5, 0.0)  # tried in this order, longest first
GAP_ROUNDS = 4              # store + load pairs per gap step
TIMED_PINGS = 5             # per actuator
POSITION_SLACK = 20         # counts beyond the calibrated range still accepted
RFT80_RESOLUTION = np.array([0.1, 0.1, 0.1, 0.005, 0.005, 0.005])  # [N, N m], RM §4.1
NOISE_FACTOR = 5.0          # std above this many resolutions at rest: noisy
SENSOR_MODEL = "RFT80-6A01"


@dataclass(frozen=True)
class Check:
    """One line of the report: `level` is ok, warn or fail; `fix` says what to do."""

    name: str
    level: str
    detail: str
    fix: str = ""

    def line(self) -> str:
        return f"{self.level:<5} {self.name}: {self.detail}" + (f" -> {self.fix}" if self.fix
                                                                  else "")


def register(hw) -> None:
    from app.devices.hardware_cli import _id_list

    s = hw.add_parser("doctor", help="bring-up report: ports, echo, actuators, sensor, timing")
    s.add_argument("--actuators", required=True, metavar="PORT", help="RS-485 serial port")
    s.add_argument("--ft", required=True, metavar="PORT", help="sensor serial port")
    s.add_argument("--baud", type=int, default=ACTUATOR_BAUD,
                   help=f"actuator bus baud (default {ACTUATOR_BAUD})")
    s.add_argument("--ft-baud", type=int, default=SENSOR_BAUD,
                   help=f"sensor baud (default {SENSOR_BAUD})")
    s.add_argument("--ids", type=_id_list, default=_id_list(ACTUATOR_IDS_TEXT),
                   help=f"IDs (default {ACTUATOR_IDS_TEXT})")
    s.add_argument("--calibration", metavar="FILE", help="calibration TOML to check")
    s.add_argument("--noise-s", type=float, default=2.0, metavar="S",
                   help="sensor noise window at rest [s] (default 2)")
    s.add_argument("--timeout", type=float, default=0.05, metavar="S",
                   help="reply timeout per request [s] (default 0.05)")
    s.add_argument("--json", action="store_true", help="print JSON instead of lines")
    add_bus_options(s)
    add_device_file_option(s)
    s.set_defaults(func=_doctor)


def _doctor(args) -> int:
    # Bad arguments first (exit 2), before any port is touched.
    if not 0.1 <= args.noise_s <= 60:
        raise InputError(f"--noise-s {args.noise_s:g}: must be in 0.1..60 s")
    if not 0.005 <= args.timeout <= 5:
        raise InputError(f"--timeout {args.timeout:g}: must be in 0.005..5 s")
    if args.ft_baud not in rp.BAUD_TO_PARAM:
        raise InputError(f"--ft-baud {args.ft_baud}: not an RFT baud rate "
                         f"({', '.join(map(str, sorted(rp.BAUD_TO_PARAM)))})")
    config = hardware_config(args.baud, args.echo, args.write_gap_ms, args.read_gap_ms,
                             args.turnaround_ms)
    act = load_description(args.device_file).actuator
    calibration = read_calibration(args.calibration, (act.min_length, act.max_length)) \
        if args.calibration else None
    checks: list[Check] = []
    figures: dict = {}
    if _port(checks, "actuator port", args.actuators):
        _bus(checks, figures, args, config.profile, calibration)
    if _port(checks, "sensor port", args.ft):
        _sensor(checks, figures, args)
    failed = any(c.level == "fail" for c in checks)
    if args.json:
        print(json.dumps({"ok": not failed, "checks": [asdict(c) for c in checks],
                          "figures": figures}))
    else:
        for c in checks:
            print(c.line())
        fails, warns = (sum(c.level == x for c in checks) for x in ("fail", "warn"))
        print(f"{len(checks)} checks: {fails} failed, {warns} warnings")
    return 1 if failed else 0


# -- ports -----------------------------------------------------------------------------
def _port(checks: list[Check], name: str, path: str) -> bool:
    if not os.path.exists(path):
        checks.append(Check(name, "fail", f"{path}: no such device",
                            "plug the adapter in, or name its port (ls /dev/serial/by-id/)"))
        return False
    if not os.access(path, os.R_OK | os.W_OK):
        checks.append(Check(name, "fail", f"{path}: permission denied",
                            "add the user to group dialout (sudo usermod -aG dialout $USER) "
                            "and log in again"))
        return False
    try:
        serial.Serial(path, exclusive=True).close()
    except (serial.SerialException, OSError) as exc:
        busy = "lock" in str(exc) or getattr(exc, "errno", None) in (11, 16)
        checks.append(Check(name, "fail", f"{path}: {'in use' if busy else 'cannot open'} "
                                          f"({str(exc).splitlines()[0]})",
                            f"close the program holding it (fuser {path})" if busy else
                            "check that it is a serial device"))
        return False
    checks.append(Check(name, "ok", f"{path}: present, read/write, not in use"))
    return True


# -- actuator bus ------------------------------------------------------------------------
def _bus(checks, figures, args, configured: BusProfile, calibration) -> None:
    # The checks run with gaps no shorter than the manual's, so that a too-short profile
    # shows in the gap check only, not as actuators that seem not to answer.
    safe = BusProfile(max(configured.write_gap_s, DEFAULT_WRITE_GAP_S),
                      max(configured.read_gap_s, DEFAULT_READ_GAP_S), configured.turnaround_s)
    bus = MightyZapBus(args.actuators, args.baud, timeout_s=args.timeout, retries=1,
                       echo="off", profile=safe)
    try:
        _echo(checks, figures, bus, args.echo)
        first = len(checks)
        present = _actuators(checks, bus, args.ids, calibration)
        if not present:
            del checks[first:]  # one line says it: none answers at this baud
            _baud_probe(checks, args, bus)
            return
        _timing(checks, figures, bus, present, configured)
        _calibration(checks, bus, present, calibration)
    except DriverError as exc:
        checks.append(Check("actuator bus", "fail", str(exc),
                            "check the wiring and the termination, then run the doctor again"))
    finally:
        bus.close()


def _echo(checks, figures, bus: MightyZapBus, wanted: str) -> None:
    echoes = bus.detect_echo()
    bus.echo_on = echoes  # the truth, so the other checks work whatever was asked
    figures["echo"] = echoes
    if wanted == "auto":
        checks.append(Check("echo", "warn", "echo detected (the adapter hears its own requests)",
                            "using --echo on (auto does this at every open)") if echoes else
                      Check("echo", "ok", "no echo (the adapter's receiver is off while it sends)"))
    elif (wanted == "on") == echoes:
        checks.append(Check("echo", "ok", f"--echo {wanted} matches the adapter"))
    else:
        checks.append(Check("echo", "fail", f"--echo {wanted}, but the adapter "
                                            f"{'echoes' if echoes else 'does not echo'}",
                            f"use --echo {'on' if echoes else 'off'} or auto"))


def _actuators(checks, bus: MightyZapBus, ids: list[int], calibration) -> list[int]:
    present = []
    cal = {c.device_id: c for c in calibration or ()}
    for device_id in ids:
        name = f"actuator {device_id}"
        try:
            status = bus.ping(device_id)
        except DriverTimeout:
            checks.append(Check(name, "fail", "no answer",
                                "check its cable and power, or give it this ID (a factory unit "
                                "is ID 0: hw scan --ids 0-253)"))
            continue
        present.append(device_id)
        firmware = bus.read_register(device_id, ir.FIRMWARE_VERSION)
        volts = bus.present_voltage(device_id)
        short = bus.read_register(device_id, ir.SHORT_STROKE_LIMIT)
        long = bus.read_register(device_id, ir.LONG_STROKE_LIMIT)
        mode = bus.read_register(device_id, ir.FEEDBACK_RETURN_MODE)
        detail = (f"firmware v{firmware / 10:.1f}, {volts:.1f} V, stroke limits {short}..{long}, "
                  f"feedback mode {mode}, temperature not readable (no 12Lf register)")
        c = cal.get(device_id)
        if status.overload:
            checks.append(Check(name, "fail", f"overload shutdown; {detail}",
                                "free the rod, then restart it or cycle its power"))
        elif status.voltage_error:
            checks.append(Check(name, "fail", f"input voltage out of range; {detail}",
                                "supply 7..13 V (12 V nominal)"))
        elif c is not None and (c.counts_min < short or c.counts_max > long):
            checks.append(Check(name, "warn", f"stroke limits clip the calibrated "
                                              f"{c.counts_min}..{c.counts_max}; {detail}",
                                "widen the stroke limit registers (0x06, 0x08) to the full range"))
        elif mode != ir.FEEDBACK_LOAD_ONLY:
            checks.append(Check(name, "warn", detail, "fine: the hardware backend writes "
                                                      "feedback mode 1 at open (EEPROM)"))
        else:
            checks.append(Check(name, "ok", detail))
    return present


def _baud_probe(checks, args, bus: MightyZapBus) -> None:
    bus.close()
    for baud in (b for b in ir.BAUD_CODES if b != args.baud):
        probe = MightyZapBus(args.actuators, baud, timeout_s=args.timeout, retries=0,
                             echo="auto", profile=bus.profile)
        try:
            found = probe.scan(args.ids[:2])
        except DriverError:
            found = []
        finally:
            probe.close()
        if found:
            checks.append(Check("baud", "fail", f"no actuator (IDs {_ids(args.ids)}) answers at "
                                                f"{args.baud} bps; ID {found[0]} answers at "
                                                f"{baud} bps", f"use --baud {baud}"))
            return
    checks.append(Check("baud", "fail", f"no actuator (IDs {_ids(args.ids)}) answers at any baud "
                                        f"rate ({', '.join(map(str, ir.BAUD_CODES))})",
                        "check the 12 V supply, the RS-485 wiring (D+/D-) and the IDs"))


def _ids(ids: list[int]) -> str:
    from app.devices.hardware_cli import _ranges

    return _ranges(ids)


def _timing(checks, figures, bus: MightyZapBus, present: list[int],
            configured: BusProfile) -> None:
    safe = bus.profile
    rtts = [bus.timed_ping(i) for i in present for _ in range(TIMED_PINGS)]
    wire_s = 2 * ir.feedback_length(0) * BITS_PER_BYTE / bus.port.baud
    rtt = statistics.median(rtts)
    turnaround = max(0.0, sorted(rtts)[int(0.9 * (len(rtts) - 1))] - wire_s)
    shortest = None
    for gap_ms in GAP_STEPS_MS:
        bus.profile = BusProfile(gap_ms / 1e3, gap_ms / 1e3, configured.turnaround_s)
        if not _lossless(bus, present[0]):
            break
        shortest = gap_ms
    bus.profile = safe
    gap_s = max(1.0, 2 * (shortest or 0.0)) / 1e3  # twice the shortest lossless, >= 1 ms
    suggested = BusProfile(gap_s, gap_s, round(max(turnaround, 0.0005), 4))
    rate = _rate(bus.port.baud, len(present), configured)
    rate_suggested = _rate(bus.port.baud, len(present), suggested)
    figures.update(round_trip_ms=round(rtt * 1e3, 2), turnaround_ms=round(turnaround * 1e3, 2),
                   shortest_lossless_gap_ms=shortest, control_rate_hz=round(rate, 2),
                   suggested=dict(write_gap_ms=suggested.write_gap_s * 1e3,
                                  read_gap_ms=suggested.read_gap_s * 1e3,
                                  turnaround_ms=suggested.turnaround_s * 1e3,
                                  control_rate_hz=round(rate_suggested, 2)))
    checks.append(Check("round trip", "ok", f"{rtt * 1e3:.1f} ms per packet (median of "
                                            f"{len(rtts)}), turnaround {turnaround * 1e3:.1f} ms "
                                            f"beyond the {wire_s * 1e3:.1f} ms on the wire"))
    advice = (f"suggested --write-gap-ms {suggested.write_gap_s * 1e3:g} --read-gap-ms "
              f"{suggested.read_gap_s * 1e3:g} --turnaround-ms {suggested.turnaround_s * 1e3:g} "
              f"({rate_suggested:.1f} Hz)")
    gaps = f"{configured.write_gap_s * 1e3:g}/{configured.read_gap_s * 1e3:g} ms"
    if shortest is None:
        checks.append(Check("gaps", "fail", f"packets lost even {GAP_STEPS_MS[0]:g} ms apart",
                            "check the termination (120 ohm) and ground, or lower the baud"))
    elif min(configured.write_gap_s, configured.read_gap_s) * 1e3 < shortest:
        checks.append(Check("gaps", "warn", f"the configured gaps ({gaps}) are shorter than the "
                                            f"bus tolerates ({shortest:g} ms)", advice))
    else:
        checks.append(Check("gaps", "ok", f"no packet lost down to {shortest:g} ms gaps; control "
                                          f"rate {rate:.1f} Hz with the configured {gaps}",
                            advice))


def _lossless(bus: MightyZapBus, device_id: int) -> bool:
    """GAP_ROUNDS of a write-only store (LED off, the default) then a load, none lost."""
    lost = bus.lost_replies
    retries, bus.retries = bus.retries, 0
    try:
        for _ in range(GAP_ROUNDS):
            bus.write_register(device_id, ir.LED, 0)
            bus.present_position(device_id)
    except DriverTimeout:
        return False
    finally:
        bus.retries = retries
    return bus.lost_replies == lost


def _rate(baud: int, n: int, profile: BusProfile) -> float:
    spec = CycleSpec(n_actuators=n, write_goal_current=True, profile=profile)
    return cycle_timing(baud, spec=spec).max_rate_hz


def _calibration(checks, bus: MightyZapBus, present: list[int], calibration) -> None:
    if calibration is None:
        checks.append(Check("calibration", "warn", "no --calibration file: the backend would "
                                                   "use the nominal counts map",
                            "run hw calibrate --out FILE, then pass --calibration FILE"))
        return
    missing = [c.device_id for c in calibration if c.device_id not in present]
    if missing:
        checks.append(Check("calibration", "fail", f"IDs {missing} of the file do not answer",
                            "check the file is for this device, or the actuators' IDs"))
        return
    outside = []
    for c in calibration:
        counts = bus.present_position(c.device_id)
        if not c.counts_min - POSITION_SLACK <= counts <= c.counts_max + POSITION_SLACK:
            outside.append(f"ID {c.device_id} at {counts} (calibrated {c.counts_min}.."
                           f"{c.counts_max})")
    if outside:
        checks.append(Check("calibration", "fail", "; ".join(outside),
                            "recalibrate with hw calibrate, or use this device's file"))
    else:
        checks.append(Check("calibration", "ok", f"{len(calibration)} actuators, every present "
                                                 "position within its calibrated range"))


# -- sensor ----------------------------------------------------------------------------
def _sensor(checks, figures, args) -> None:
    sensor = RftSensor(args.ft, args.ft_baud, timeout_s=0.2, retries=1)
    try:
        sensor.stop_streaming()  # it may still stream from an earlier session
        time.sleep(0.02)
        try:
            model = sensor.read_model_name()
        except DriverTimeout:
            sensor.close()
            _sensor_baud_probe(checks, args)
            return
        firmware, serial_no = sensor.read_firmware_version(), sensor.read_serial_number()
        rate, cutoff = sensor.read_output_rate(), sensor.read_filter()
        identity = f"{model} serial {serial_no} firmware {firmware}"
        if model.startswith(SENSOR_MODEL):
            checks.append(Check("sensor", "ok", identity))
        else:
            checks.append(Check("sensor", "fail", f"{identity}: expected {SENSOR_MODEL}",
                                f"connect the {SENSOR_MODEL} (the backend's dividers are its)"))
        filt = "off" if cutoff is None else f"{cutoff} Hz low-pass"
        checks.append(Check("sensor settings", "ok", f"output {rate} Hz, filter {filt} (the "
                                                     "backend sets 333 Hz, 100 Hz at open)"))
        counts = sensor.read_overload_count()
        if any(counts):
            checks.append(Check("sensor overloads", "warn", "overload counts fx..tz "
                                                            f"{list(counts)}",
                                "it was loaded past 120 % of capacity: check it for damage"))
        else:
            checks.append(Check("sensor overloads", "ok", "no overload recorded"))
        _noise(checks, figures, sensor, rate, args.noise_s)
    except DriverError as exc:
        checks.append(Check("sensor", "fail", str(exc), "check its cable and 5 V power"))
    finally:
        sensor.close()


def _sensor_baud_probe(checks, args) -> None:
    for baud in (b for b in rp.BAUD_TO_PARAM if b != args.ft_baud):
        probe = RftSensor(args.ft, baud, timeout_s=0.1, retries=0)
        try:
            probe.read_model_name()
        except DriverError:
            continue
        finally:
            probe.close()
        checks.append(Check("sensor", "fail", f"no answer at {args.ft_baud} bps; it answers "
                                              f"at {baud} bps", f"use --ft-baud {baud}"))
        return
    checks.append(Check("sensor", "fail", f"no answer at {args.ft_baud} bps (nor at any "
                                          "other RFT baud rate)",
                        "check its 5 V power and its TX/RX wiring"))


def _noise(checks, figures, sensor: RftSensor, rate_hz: int, window_s: float) -> None:
    sensor.start_streaming()
    t0 = time.monotonic()
    samples = []
    while time.monotonic() - t0 < window_s:
        samples += sensor.poll()
        time.sleep(0.005)
    sensor.stop_streaming()
    measured = len(samples) / window_s
    figures.update(sensor_frames_hz=round(measured, 1))
    if len(samples) < 2:
        checks.append(Check("sensor stream", "fail", f"{len(samples)} frames in {window_s:g} s",
                            "check the sensor's TX line and --ft-baud"))
        return
    std = np.std(np.array([s.wrench for s in samples]), axis=0)
    figures.update(sensor_noise_std=[round(float(v), 5) for v in std])
    detail = (f"{measured:.0f} of {rate_hz} frames/s; noise at rest std fx,fy,fz "
              f"{', '.join(f'{v:.3f}' for v in std[:3])} N, tx,ty,tz "
              f"{', '.join(f'{v * 1e3:.1f}' for v in std[3:])} mN m")
    if measured < 0.8 * rate_hz:
        checks.append(Check("sensor stream", "warn", detail,
                            f"set the adapter's low_latency flag (setserial {sensor.port.path} "
                            "low_latency)"))
    elif np.any(std > NOISE_FACTOR * RFT80_RESOLUTION):
        checks.append(Check("sensor stream", "warn", detail,
                            "keep the handle untouched during the check; check the cable shield "
                            "and ground"))
    else:
        checks.append(Check("sensor stream", "ok", detail))
