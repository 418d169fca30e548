"""Reading TOML input files with errors that name the file, the key and the reason.

Every user file (device, faults, world, scenario, calibration) is read through
`load_toml` and walked with `Table`, so each error reads the same way:

    faults.toml: leg[2].rho.constant: expected a number, got 'high'

Keys a table does not know are errors too (`Table.finish`), so typos never pass
silently.
"""

from __future__ import annotations

import math
import tomllib
from pathlib import Path
from typing import Any, Literal, overload

from sim.errors import InputError

_MISSING = object()
MAX_SEED = 2**32 - 1  # every seed a user gives (numpy's 32-bit seed range)
MAX_DURATION_S = 3600.0  # the longest run or simulation a command accepts [s]


def load_toml(path: str | Path) -> Table:
    """Parse a TOML file into a `Table`; a missing file or bad syntax is an `InputError`."""
    path = Path(path)
    text = read_text(path)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"{path}: not valid TOML ({exc})") from None
    except RecursionError:
        raise InputError(f"{path}: not valid TOML (nested too deeply)") from None
    return Table(data, source=str(path))


def read_text(path: str | Path) -> str:
    """A user's text file as UTF-8; missing, unreadable or not UTF-8 is an `InputError`."""
    path = Path(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise InputError(f"{path}: file not found") from None
    except UnicodeDecodeError as exc:
        raise InputError(f"{path}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at "
                         f"offset {exc.start}); save the file as UTF-8") from None
    except OSError as exc:
        raise InputError(f"{path}: cannot read file ({exc.strerror})") from None


def describe_range(min: float | None = None, max: float | None = None, positive: bool = False,
                   unit: str = "") -> str:
    """The allowed range in words for a message: "in (0, 100] kg", ">= 0 s", "<= 5"."""
    u = f" {unit}" if unit else ""
    if (positive or min is not None) and max is not None:
        return f"in {'(0' if positive else f'[{min:g}'}, {max:g}]{u}"
    if positive:
        return f"> 0{u}"
    if min is not None:
        return f">= {min:g}{u}"
    return f"<= {max:g}{u}" if max is not None else "finite"


def _type_name(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "a list", dict: "a table"}.get(type(value), type(value).__name__)


class Table:
    """A TOML table that remembers where it came from, for error messages."""

    def __init__(self, data: dict, source: str, prefix: str = "") -> None:
        self.data = data
        self.source = source
        self.prefix = prefix
        self._used: set[str] = set()

    # -- errors ---------------------------------------------------------------
    def where(self, key: str | None = None) -> str:
        name = f"{self.prefix}{key}" if key is not None else self.prefix.rstrip(".")
        return f"{self.source}: {name}" if name else self.source

    def error(self, key: str | None, reason: str) -> InputError:
        return InputError(f"{self.where(key)}: {reason}")

    # -- access ---------------------------------------------------------------
    def __contains__(self, key: str) -> bool:
        return key in self.data

    def keys(self) -> list[str]:
        return list(self.data)

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        self._used.add(key)
        if key not in self.data:
            if default is _MISSING:
                raise self.error(key, "missing (required)")
            return default
        return self.data[key]

    def number(self, key: str, default: Any = _MISSING, *, min: float | None = None,
               max: float | None = None, positive: bool = False, unit: str = "") -> float:
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        return self.check_number(key, value, min=min, max=max, positive=positive, unit=unit)

    def check_number(self, key: str, value: Any, *, min: float | None = None,
                     max: float | None = None, positive: bool = False, unit: str = "") -> float:
        """`value` as a float within the physical range given; the message states the range."""
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"expected a number, got {_type_name(value)} {value!r}")
        try:
            number = float(value)
        except OverflowError:
            number = math.inf if value > 0 else -math.inf
        allowed = describe_range(min, max, positive, unit)
        if not math.isfinite(number):
            raise self.error(key, f"expected a finite number {allowed}, got {number}")
        if ((positive and number <= 0) or (min is not None and number < min)
                or (max is not None and number > max)):
            raise self.error(key, f"must be {allowed}, got {number:g}")
        return number

    def integer(self, key: str, default: Any = _MISSING, *, min: int | None = None,
                max: int | None = None) -> int:
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected an integer, got {_type_name(value)} {value!r}")
        if (min is not None and value < min) or (max is not None and value > max):
            shown = f"{value}" if abs(value) < 10**15 else f"an integer of {len(str(value))} digits"
            raise self.error(key, f"must be an integer {describe_range(min, max)}, got {shown}")
        return value

    def string(self, key: str, default: Any = _MISSING, *, choices: tuple[str, ...] = ()) -> str:
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, str):
            raise self.error(key, f"expected a string, got {_type_name(value)} {value!r}")
        if choices and value not in choices:
            raise self.error(key, f"unknown value {value!r}; expected one of {', '.join(choices)}")
        return value

    def boolean(self, key: str, default: Any = _MISSING) -> bool:
        value = self.raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {_type_name(value)} {value!r}")
        return value

    @overload
    def vector(self, key: str, n: Literal[2], default: Any = _MISSING, *,
               min: float | None = None, max: float | None = None, unit: str = ""
               ) -> tuple[float, float]: ...

    @overload
    def vector(self, key: str, n: Literal[3], default: Any = _MISSING, *,
               min: float | None = None, max: float | None = None, unit: str = ""
               ) -> tuple[float, float, float]: ...

    @overload
    def vector(self, key: str, n: int | None = None, default: Any = _MISSING, *,
               min: float | None = None, max: float | None = None, unit: str = ""
               ) -> tuple[float, ...]: ...

    def vector(self, key: str, n: int | None = None, default: Any = _MISSING, *,
               min: float | None = None, max: float | None = None, unit: str = ""
               ) -> tuple[float, ...]:
        """A list of numbers, of length `n` when given, each within [min, max] (a 2- or
        3-vector types as a pair or a triple)."""
        value = self.raw(key, default)
        if value is default and default is not _MISSING:
            return value
        if not isinstance(value, list):
            raise self.error(key, f"expected a list of numbers, got {_type_name(value)} {value!r}")
        if n is not None and len(value) != n:
            raise self.error(key, f"expected {n} numbers, got {len(value)}")
        return tuple(self.check_number(f"{key}[{i}]", v, min=min, max=max, unit=unit)
                     for i, v in enumerate(value))

    def matrix(self, key: str, rows: int, cols: int, *, min: float | None = None,
               max: float | None = None, unit: str = "") -> tuple[tuple[float, ...], ...]:
        value = self.raw(key)
        if not isinstance(value, list) or len(value) != rows:
            got = len(value) if isinstance(value, list) else _type_name(value)
            raise self.error(key, f"expected {rows} rows of {cols} numbers, got {got}")
        out = []
        for i, row in enumerate(value):
            if not isinstance(row, list) or len(row) != cols:
                raise self.error(f"{key}[{i}]", f"expected {cols} numbers, got {row!r}")
            out.append(tuple(self.check_number(f"{key}[{i}][{j}]", v, min=min, max=max, unit=unit)
                             for j, v in enumerate(row)))
        return tuple(out)

    def table(self, key: str, default: Any = _MISSING) -> Table:
        value = self.raw(key, {} if default is not _MISSING else _MISSING)
        if not isinstance(value, dict):
            raise self.error(key, f"expected a table, got {_type_name(value)} {value!r}")
        return Table(value, self.source, f"{self.prefix}{key}.")

    def tables(self, key: str) -> list[Table]:
        """An array of tables (`[[key]]`); absent means empty."""
        value = self.raw(key, [])
        if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
            raise self.error(key, "expected an array of tables ([[" + key + "]])")
        return [Table(v, self.source, f"{self.prefix}{key}[{i}].") for i, v in enumerate(value)]

    def finish(self) -> None:
        """Raise on keys nobody asked for (typos, unsupported options)."""
        unknown = [k for k in self.data if k not in self._used]
        if unknown:
            known = ", ".join(sorted(self._used)) or "none"
            raise self.error(unknown[0], f"unknown key (known keys here: {known})")
