"""Gain overrides from a TOML file: `[controller.overrides]` (as `best_gains.toml` and
scenarios write them) or gain keys at the top level."""

from __future__ import annotations

from pathlib import Path

from app.control.gains import GAIN_NAMES
from sim.table import Table, load_toml


def read_overrides_table(t: Table) -> dict:
    changes = {}
    for key in list(t.data):
        if key not in GAIN_NAMES:
            raise t.error(key, f"unknown gain; known: {', '.join(GAIN_NAMES)}")
        changes[key] = (t.integer(key, min=1) if key in ("l", "h", "p", "q")
                        else t.number(key, positive=True))
    t.finish()
    return changes


def load_overrides(path: str | Path) -> tuple[dict, dict]:
    """(overrides, {"name": ..., "preset": ...} of the file's [controller] table if any)."""
    doc = load_toml(path)
    if "controller" not in doc:
        return read_overrides_table(doc), {}
    c = doc.table("controller")
    meta = {k: c.string(k) for k in ("name", "preset") if k in c}
    overrides = read_overrides_table(c.table("overrides", {}))
    c.finish()
    for key in list(doc.data):
        if key != "controller":
            doc.raw(key)
    return overrides, meta
