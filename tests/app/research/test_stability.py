"""The sampled-loop stability analysis: the thesis's bound, and agreement with simulation."""

from __future__ import annotations

import json

import pytest

from app.cli import main
from app.control.gains import GAIN_PRESETS
from app.devices.description import DeviceDescription
from app.research.run_config import RunConfig
from app.research.runs import run
from app.research.stability import analyze, inertia_ratios

IDENTIFIED = {a: 1.0 for a in ("x", "y", "z", "roll", "pitch", "yaw")}


def test_experiment_gains_are_unstable_and_simulation_gains_stable():
    assert not analyze("proposed", GAIN_PRESETS["experiment"], 1e-3, IDENTIFIED).stable
    for name in ("proposed", "ftc-nftsmc1", "nftsmc"):
        assert analyze(name, GAIN_PRESETS["simulation"], 1e-3, IDENTIFIED).stable


def test_a_slower_observer_destabilizes_the_loop():
    # the bound the thesis's experiment gains break: at fixed k2, raising mu crosses it once
    verdicts = [analyze("proposed", GAIN_PRESETS["simulation"].replace(mu=mu), 1e-3,
                        IDENTIFIED).stable for mu in (0.003, 0.005, 0.01, 0.02, 0.03, 0.05)]
    assert verdicts[0] and not verdicts[-1]
    assert verdicts == sorted(verdicts, reverse=True)


def test_inertia_ratio_of_the_identified_model_is_one():
    kappas = inertia_ratios(DeviceDescription.default(), "identified")
    assert all(abs(k - 1.0) < 1e-9 for k in kappas.values())
    light = inertia_ratios(DeviceDescription.default(), "platform")
    assert all(0 < k < 0.5 for k in light.values())


# (controller, preset, overrides): clearly stable or clearly unstable (slowest mode > 1/s)
SETS = [
    ("proposed", "simulation", {}, True),
    ("proposed", "simulation", {"mu": 0.012}, True),
    ("ftc-nftsmc1", "simulation", {}, True),
    ("nftsmc", "experiment", {}, True),
    ("proposed", "experiment", {}, False),
    ("proposed", "simulation", {"mu": 0.03}, False),
    ("proposed", "experiment", {"mu": 0.06}, False),
]


@pytest.mark.parametrize("controller, preset, overrides, stable", SETS)
def test_analysis_agrees_with_simulation(controller, preset, overrides, stable):
    g = GAIN_PRESETS[preset].replace(**overrides)
    analysis = analyze(controller, g, 1e-3, IDENTIFIED)
    assert analysis.stable is stable and not analysis.near_boundary
    row = run(RunConfig(task="table2", duration=6.0, controller=controller, preset=preset,
                        overrides=tuple(sorted(overrides.items())), faults="none",
                        start="on-trajectory", nominal="identified"))
    if stable:
        assert row["outcome"] == "ok" and row["mae_roll"] < 0.02   # bounded: no divergence
    else:
        assert row["outcome"].startswith("safe-stop")


def test_cli_json_and_exit_codes(tmp_path, capsys):
    assert main(["analyze", "--preset", "experiment", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["stable"] is False and doc["margin"] < 0 and set(doc["axes"]) == {
        "x", "y", "z", "roll", "pitch", "yaw"}
    assert main(["analyze"]) == 0
    assert "verdict: STABLE" in capsys.readouterr().out
    f = tmp_path / "o.toml"
    f.write_text("[controller]\nname = \"proposed\"\n[controller.overrides]\nmu = -1\n")
    assert main(["analyze", "--overrides", str(f)]) == 2
    assert "o.toml: controller.overrides.mu: must be > 0" in capsys.readouterr().err
