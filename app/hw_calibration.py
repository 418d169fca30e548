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
(`drivers.calibration.LegCalibration`).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from app.config import load_toml
from app.errors import InputError
from drivers.calibration import LegCalibration
from drivers.errors import DriverInputError

FORMAT = "haptic-teleop/actuator-calibration/1"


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


def read_calibration(path: str | Path) -> tuple[LegCalibration, ...]:
    """The legs of a calibration file, in thesis order; any problem is an `InputError`."""
    doc = load_toml(path)
    doc.string("format", choices=(FORMAT,))
    doc.string("device", "")
    doc.string("port", "")
    legs = []
    for table in doc.tables("actuator"):
        leg = table.integer("leg", min=1)
        try:
            cal = LegCalibration(
                leg - 1, table.integer("id", min=0), table.integer("counts_min", min=0),
                table.integer("counts_max", min=0), table.number("length_min", positive=True),
                table.number("length_max", positive=True))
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


def _quote(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'
