"""Results of a campaign on disk: one Parquet part file per finished run, merged on demand.

Parquet files are not appendable, so each finished run is written at once to
`parts/<run key>.parquet` (via a temporary name and a rename, so a killed
process never leaves half a file); the keys present are the finished runs.
`results.parquet` is the merge of all parts, rewritten at the end (and after an
interrupt).
"""

from __future__ import annotations

import os
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq


class ResultsStore:
    def __init__(self, out: Path) -> None:
        self.out = Path(out)
        self.parts = self.out / "parts"
        self.parts.mkdir(parents=True, exist_ok=True)

    def finished(self) -> set[str]:
        return {p.stem for p in self.parts.glob("*.parquet")}

    def append(self, key: str, row: dict) -> None:
        tmp = self.parts / f".{key}.tmp"
        pq.write_table(pa.Table.from_pylist([row]), tmp)
        os.replace(tmp, self.parts / f"{key}.parquet")

    def rows(self, keys: list[str] | None = None) -> list[dict]:
        """The stored rows (of `keys`, in that order, when given)."""
        paths = ([self.parts / f"{k}.parquet" for k in keys] if keys is not None
                 else sorted(self.parts.glob("*.parquet")))
        out = []
        for p in paths:
            if p.exists():
                out.extend(pq.read_table(p).to_pylist())
        return out

    def merge(self, keys: list[str]) -> Path:
        """Write `results.parquet`: the rows of `keys` (the campaign's runs, in order)."""
        rows = self.rows(keys)
        path = self.out / "results.parquet"
        tmp = self.out / ".results.parquet.tmp"
        pq.write_table(pa.Table.from_pylist(rows), tmp)
        os.replace(tmp, path)
        return path
