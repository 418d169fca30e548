import json

from app.control.metrics import METRIC_KEYS
from app.reproduce.table9 import THESIS, Table9Settings, markdown, run_one


def test_table9_run_reports_mae_outcome_and_thesis_numbers(desc):
    settings = Table9Settings(duration=11.0)
    run = run_one("proposed", "simulation", settings, desc)
    summary = run.summary()
    assert summary["outcome"] == "ok"
    assert 0 < summary["mae_x"] < 1e-3 and 0 < summary["mae_y"] < 1e-3
    assert summary["mae_x_after_fault"] is not None
    # The operator really swings the handle by several millimetres.
    assert max(abs(run.ref_xy[:, 0])) > 0.004 and max(abs(run.ref_xy[:, 1])) > 0.004
    assert set(METRIC_KEYS) <= set(summary)
    assert summary["chattering_n_per_s"] > 0 and summary["eso_peak"] > 0
    text = markdown({"Proposed FTC (simulation)": summary}, settings)
    assert f"{THESIS['Proposed FTC'][0]:.4g}" in text and "| ok |" in text
    # the explanation: k2 mu^2 concerns the observer controllers, NFTSMC its velocity filter
    assert "NFTSMC has no observer and that condition does not concern it" in text
    assert "velocity filter follows mu to 90 ms" in text
    json.dumps(summary, allow_nan=False)


def test_experiment_adjusted_gains_complete(desc):
    run = run_one("proposed", "experiment-adjusted", Table9Settings(duration=11.0), desc)
    assert run.outcome == "ok"
    assert run.summary()["mae_x"] < 1e-3


def test_experiment_gains_end_in_a_reported_safe_stop(desc):
    run = run_one("proposed", "experiment", Table9Settings(duration=11.0), desc)
    assert run.outcome.startswith("safe-stop: ")
