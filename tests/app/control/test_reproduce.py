"""`haptic-teleop reproduce fig5` and the table report."""

import json
import time

from app.cli import main
from app.control.reproduce import THESIS_MAE, TableSettings, markdown_table


def test_fig5_finishes_in_seconds_and_nrl_is_first(tmp_path):
    t0 = time.perf_counter()
    assert main(["reproduce", "fig5", "--out", str(tmp_path)]) == 0
    assert time.perf_counter() - t0 < 15.0
    assert (tmp_path / "fig5.png").stat().st_size > 10_000
    records = json.loads((tmp_path / "fig5.json").read_text())
    assert len(records) == 24
    assert set(records[0]) == {"law", "s0", "threshold", "time_s"}
    times = {(r["law"], r["s0"], r["threshold"]): r["time_s"] for r in records}
    for s0 in (10.0, 1.0):
        assert times[("NRL", s0, 0.01)] < times[("QPRL", s0, 0.01)]
        assert times[("NRL", s0, 0.01)] < times[("DPRL", s0, 0.01)]
    # the thesis's claims: above |s| = 1 NRL beats DPRL
    assert times[("NRL", 10.0, 1.0)] < times[("DPRL", 10.0, 1.0)]


def test_reproduce_rejects_a_short_duration(tmp_path, capsys):
    assert main(["reproduce", "table2", "--out", str(tmp_path), "--duration", "3"]) == 2
    assert "--duration: must be > 5 s" in capsys.readouterr().err


def test_markdown_puts_thesis_numbers_beside_ours():
    axes = ("x", "y", "z", "roll", "pitch", "yaw")
    summ = {"mae": dict.fromkeys(axes, 1e-4), "mae_before_fault": dict.fromkeys(axes, 1e-4),
            "mae_after_fault": dict.fromkeys(axes, 1e-4),
            "peak_error_after_fault": dict.fromkeys(axes, 1e-3), "max_leg_force_n": 2.0}
    text = markdown_table("table2", {"Proposed FTC": summ}, TableSettings())
    assert "| Proposed FTC | ours | 0.0001 |" in text
    assert f"| Proposed FTC | thesis | {THESIS_MAE['Proposed FTC'][0]:.4g} |" in text
