"""Tuning: a toy optimum is found, a study resumes from SQLite, the stability pre-check."""

from __future__ import annotations

from pathlib import Path

import optuna
import pytest

from app.cli import main
from app.research.overrides_file import load_overrides
from app.research.tuning import open_study, spec_objective, suggest
from app.research.tuning_file import GainRange, load_tuning

SMOKE = Path(__file__).resolve().parents[3] / "app" / "data" / "tuning" / "smoke.toml"
SPACE = (GainRange("k2", 100.0, 5000.0, log=True), GainRange("mu", 0.001, 0.1, log=True))


@pytest.mark.parametrize("sampler, trials", [("tpe", 60), ("cmaes", 60)])
def test_toy_objective_optimum_is_found(sampler, trials):
    # known optimum k2 = 1500, mu = 0.01, in log coordinates
    import math

    def toy(trial):
        g = suggest(trial, SPACE)
        return (math.log(g["k2"] / 1500.0)) ** 2 + (math.log(g["mu"] / 0.01)) ** 2

    study = open_study("toy", optuna.storages.InMemoryStorage(), sampler, seed=1)
    study.optimize(toy, n_trials=trials)
    best = study.best_params
    assert abs(math.log(best["k2"] / 1500.0)) < 0.25
    assert abs(math.log(best["mu"] / 0.01)) < 0.25


def test_unstable_candidates_are_rejected_before_they_run():
    spec = load_tuning(SMOKE)
    ran = []

    def fake_run(config):
        ran.append(config)
        raise AssertionError("an unstable candidate must not run")

    objective = spec_objective(spec, run_fn=fake_run)
    study = optuna.create_study()
    study.enqueue_trial({"k2": 400.0, "mu": 0.09})   # the thesis's experiment gains
    study.optimize(objective, n_trials=1)
    t = study.trials[0]
    assert t.user_attrs["outcome"].startswith("rejected")
    assert t.value >= 2 * spec.objective.failure and not ran


def test_study_resumes_from_its_sqlite_file(tmp_path, capsys):
    out = tmp_path / "study"
    assert main(["tune", str(SMOKE), "--out", str(out), "--trials", "2"]) == 0
    storage = f"sqlite:///{out / 'study.db'}"
    assert len(optuna.load_study(study_name="smoke", storage=storage).trials) == 2
    assert main(["tune", str(SMOKE), "--out", str(out), "--trials", "1"]) == 0
    study = optuna.load_study(study_name="smoke", storage=storage)
    assert [t.number for t in study.trials] == [0, 1, 2]
    overrides, meta = load_overrides(out / "best_gains.toml")
    assert meta == {"name": "proposed", "preset": "experiment"}
    assert set(overrides) == {"k2", "mu"}
    report = (out / "report.md").read_text()
    assert "Held-out draws" in report and "preset simulation" in report
    assert "preset experiment | UNSTABLE" in report
    assert (out / "history.png").exists()


def test_bad_tuning_file_exits_2(tmp_path, capsys):
    bad = tmp_path / "t.toml"
    bad.write_text(SMOKE.read_text().replace("k2 = { min = 100.0, max = 5000.0, log = true }",
                                             "k2 = { min = 5000.0, max = 100.0 }"))
    assert main(["tune", str(bad), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "t.toml: gains.k2: max must be > min" in err
    assert not (tmp_path / "o").exists()
