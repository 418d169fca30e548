"""Helpers of the bad-input tests: a TOML writer, the base documents, the CLI run in-process."""

from __future__ import annotations

import contextlib
import copy
import io
import json
import math
import os
import tomllib
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from app.cli import main

ROOT = Path(__file__).resolve().parents[2]


# -- TOML -------------------------------------------------------------------------------
def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v, ensure_ascii=False).replace("\x7f", "\\u007f")
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    raise TypeError(type(v))


def toml_dumps(doc: dict) -> str:
    """TOML text of `doc` (tables and arrays of tables as inline values: always valid)."""
    return "".join(f"{json.dumps(k)} = {toml_value(v)}\n" for k, v in doc.items())


def edited(doc: dict, dotted: str, value) -> dict:
    """A deep copy of `doc` with `a.b[2].c` set to `value` (`...` deletes the key)."""
    out = copy.deepcopy(doc)
    *path, last = _parse(dotted)
    node = out
    for p in path:
        node = node.setdefault(p, {}) if isinstance(node, dict) else node[p]
    if value is ...:
        del node[last]
    else:
        node[last] = value
    return out


def _parse(dotted: str) -> list:
    parts: list = []
    for piece in dotted.split("."):
        name, *idx = piece.split("[")
        if name:
            parts.append(name)
        parts += [int(i.rstrip("]")) for i in idx]
    return parts


def thesis_device() -> dict:
    with resources.as_file(resources.files("app") / "data" / "thesis_device.toml") as p:
        return tomllib.loads(Path(p).read_text())


def world_doc(name: str = "open") -> dict:
    return tomllib.loads((ROOT / "sim" / "worlds" / f"{name}.toml").read_text())


# -- the CLI in-process -------------------------------------------------------------------
@dataclass
class Result:
    code: int
    out: str
    err: str
    traceback: str | None = None
    lines: list[str] = field(default_factory=list)


def run_cli(argv: list[str], cwd: Path) -> Result:
    """`haptic-teleop argv` in this process, in `cwd`; exit code, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    old = os.getcwd()
    os.chdir(cwd)
    tb = None
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:  # argparse
                code = exc.code if isinstance(exc.code, int) else 1
            except Exception as exc:  # noqa: BLE001 - a crash is what the test reports
                import traceback

                tb = "".join(traceback.format_exception(exc))
                code = 1
    finally:
        os.chdir(old)
    e = err.getvalue()
    return Result(code, out.getvalue(), e, tb, [ln for ln in e.splitlines() if ln.strip()])


def tree(folder: Path) -> dict[str, int]:
    """Every file and folder under `folder` with its size (folders: -1)."""
    return {str(p.relative_to(folder)): (p.stat().st_size if p.is_file() else -1)
            for p in folder.rglob("*")}
