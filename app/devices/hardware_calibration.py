"""The actuator calibration file written by `haptic-teleop hw calibrate`.

Format (TOML), one `[[actuator]]` table per leg in thesis order:

    format = "haptic-teleop/actuator-calibration/1"
    device = "thesis-stewart"          # the device description it was made for
    port = "/dev/ttyUSB0"              # where it was measured (information only)

    [[actuator]]
    leg = 1                            # thesis leg number 1..6
    id = 1                             # MightyZap ID on the bus
    counts_min = 3                     # present position at the short stroke end
    counts_max = 4091                  # ... at the long stroke end
    length_min = 0.224535              # pin-to-pin leg length at counts_min [m]
    length_max = 0.315035              # pin-to-pin leg length at counts_max [m]

Counts <-> length is linear between the two points
(`drivers.calibration.LegCalibration`). IDs are 0..253, counts 0..4095 and
lengths metres (a length in millimetres is named as such); given the device's
stroke ends, every length must lie within `STROKE_SLACK_M` of them.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from app.errors import InputError
from drivers.calibration import LegCalibration
from drivers.errors import DriverInputError
from drivers.ir_protocol import MAX_ID
from drivers.mightyzap_model import MAX_POSITION
from sim.table import Table, load_toml

FORMAT = "haptic-teleop/actuator-calibration/1"
LENGTH_RANGE_M = (0.01, 2.0)  # any pin-to-pin leg length of a desktop Stewart platform [m]
STROKE_SLACK_M = 0.005        # measured ends vs the description's stroke ends [m]


def write_calibration(path: str | Path, legs: Sequence[LegCalibration], device: str,
                      port: str) -> None:
    lines = ["# MightyZap counts <-> pin-to-pin leg length, from `haptic-teleop hw calibrate`.",
             f'format = "{FORMAT}"', f"device = {_quote(device)}", f"port = {_quote(port)}"]
    for cal in legs:
        lines += ["", "[[actuator]]", f"leg = {cal.leg + 1}", f"id = {cal.device_id}",
                  f"counts_min = {cal.counts_min}", f"counts_max = {cal.counts_max}",
                  f"length_min = {cal.length_min_m:.6f}", f"length_max = {cal.length_max_m:.6f}"]
    try:
        Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")
    except OSError as exc:
        raise InputError(f"{path}: cannot write calibration ({exc.strerror})") from None


def read_calibration(path: str | Path, stroke_m: tuple[float, float] | None = None
                     ) -> tuple[LegCalibration, ...]:
    """The legs of a calibration file, in thesis order; any problem is an `InputError`.

    `stroke_m`: the device's (min, max) pin-to-pin leg lengths [m] the file must match."""
    doc = load_toml(path)
    doc.string("format", choices=(FORMAT,))
    doc.string("device", "")
    doc.string("port", "")
    legs = []
    for table in doc.tables("actuator"):
        leg = table.integer("leg", min=1, max=6)
        try:
            cal = LegCalibration(
                leg - 1, table.integer("id", min=0, max=MAX_ID),
                table.integer("counts_min", min=0, max=MAX_POSITION),
                table.integer("counts_max", min=0, max=MAX_POSITION),
                _length(table, "length_min", stroke_m and stroke_m[0]),
                _length(table, "length_max", stroke_m and stroke_m[1]))
        except DriverInputError as exc:
            raise table.error(None, str(exc)) from None
        table.finish()
        legs.append(cal)
    doc.finish()
    numbers = sorted(c.leg + 1 for c in legs)
    if numbers != list(range(1, len(legs) + 1)):
        raise InputError(f"{path}: actuator legs {numbers} must be 1..{len(legs)}, each once")
    if len({c.device_id for c in legs}) != len(legs):
        raise InputError(f"{path}: two actuators share an ID")
    return tuple(sorted(legs, key=lambda c: c.leg))


def _length(table: Table, key: str, expected_m: float | None) -> float:
    """A leg length [m]: in the physical range, not millimetres, near the device's end."""
    lo, hi = LENGTH_RANGE_M
    value = table.raw(key)
    if isinstance(value, int | float) and not isinstance(value, bool) \
            and lo <= value / 1000 <= hi:
        raise table.error(key, f"{value} looks like millimetres; lengths are metres "
                               f"(write {value / 1000:g})")
    length = table.number(key, min=lo, max=hi, unit="m")
    if expected_m is not None and abs(length - expected_m) > STROKE_SLACK_M:
        raise table.error(key, f"{length:g} m is not this device's stroke end {expected_m:g} m "
                               f"(within {STROKE_SLACK_M * 1e3:g} mm): a file for another "
                               "device? run `hw calibrate` for this one")
    return length


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
