"""Time series of a `reproduce` run beside its JSON: Parquet (pyarrow) or CSV.

One long table per reproduction, one row per control period and run, so a
researcher can make their own plots: `<name>_timeseries.parquet`, or
`<name>_timeseries.csv` when pyarrow is not installed. Columns are floats
(float32 in Parquet, t_s float64) except the text columns (`controller`,
`gains`, ...), named with their units (docs/reproduce.md lists them).
"""

from __future__ import annotations

import csv
import importlib.util
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from app.haptics.tracking import AXES, TrackingResult

LEGS = tuple(range(1, 7))  # thesis numbering in user-facing outputs


def tracking_columns(r: TrackingResult) -> dict[str, np.ndarray]:
    """The columns of one tracking run (n rows each)."""
    cols: dict[str, np.ndarray] = {"t_s": r.t}
    for name, arr in (("x_d", r.x_d), ("x_true", r.x_true), ("x_measured", r.x_measured),
                      ("s", r.s), ("x2_hat", r.x2_hat), ("x3_hat", r.x3_hat),
                      ("accel_command", r.accel_command)):
        for j, a in enumerate(AXES):
            cols[f"{name}_{a}"] = arr[:, j]
    for j, leg in enumerate(LEGS):
        cols[f"tau_command_{leg}_n"] = r.tau_command[:, j]
    for j, leg in enumerate(LEGS):
        cols[f"tau_applied_{leg}_n"] = r.tau_applied[:, j]
    cols["saturated"] = r.saturated.astype(float)
    return cols


def write_timeseries(out: Path, name: str,
                     blocks: Sequence[tuple[Mapping[str, str], Mapping[str, np.ndarray]]]) -> Path:
    """Write `blocks` (labels, columns) one under the other; return the file written.

    labels: text columns constant over a block (e.g. {"controller": "NFTSMC"});
    columns: equal-length float arrays. Blocks share the column names of the first.
    """
    if not blocks:
        raise ValueError("no time series to write")
    label_names = list(blocks[0][0])
    value_names = list(blocks[0][1])
    if importlib.util.find_spec("pyarrow") is not None:
        import pyarrow as pa
        import pyarrow.parquet as pq

        tables = []
        for labels, cols in blocks:
            n = len(next(iter(cols.values())))
            data = {k: pa.array([labels[k]] * n, pa.string()) for k in label_names}
            # float32 halves the file; its 7 digits resolve 0.03 um at 0.26 m
            data.update({k: pa.array(np.asarray(cols[k], dtype=np.float64 if k == "t_s"
                                                else np.float32)) for k in value_names})
            tables.append(pa.table(data))
        path = out / f"{name}_timeseries.parquet"
        pq.write_table(pa.concat_tables(tables), path, compression="zstd")
        return path
    path = out / f"{name}_timeseries.csv"
    with path.open("w", newline="") as f:
        w = csv.writer(f)
        w.writerow(label_names + value_names)
        for labels, cols in blocks:
            values = np.column_stack([np.asarray(cols[k], dtype=float) for k in value_names])
            head = [labels[k] for k in label_names]
            for row in values:
                w.writerow(head + [f"{v:.9g}" for v in row])
    return path
