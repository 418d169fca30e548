"""`haptic-teleop reproduce`: Figure 5, Tables 2, 4 and 6 on the bare plant, and their reports.

Table runs are short (7 s, faults from 5 s) to keep the suite fast; the
orderings asserted here already hold at that length (the full 20 s tables are
run by hand).
"""

import json
import time
from dataclasses import replace

import numpy as np
import pyarrow.parquet as pq
import pytest

from app.cli import main
from app.control.metrics import METRIC_KEYS
from app.devices.description import DeviceDescription, parse_device
from app.errors import InputError
from app.reproduce import tables as reproduce
from app.reproduce.report import markdown_table, sensitivity_markdown
from app.reproduce.tables import THESIS_MAE
from sim.mujoco_device import MujocoDevice
from sim.table import Table

AXES = ("x", "y", "z", "roll", "pitch", "yaw")
SHORT = 7.0  # [s]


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
    series = pq.read_table(tmp_path / "fig5_timeseries.parquet")
    assert "s_NRL_from_10" in series.column_names and series.num_rows == 4001


def test_reproduce_rejects_a_short_duration(tmp_path, capsys):
    assert main(["reproduce", "table2", "--out", str(tmp_path), "--duration", "3"]) == 2
    err = capsys.readouterr().err
    assert "--duration: must be" in err and "got 3" in err


@pytest.fixture(scope="module")
def tables(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    settings = reproduce.TableSettings(duration=SHORT, sensitivity=False, plots=False)
    reproduce.reproduce_table("table2", out, settings, log=lambda line: None)
    with pytest.MonkeyPatch.context() as mp:  # the baselines ran in table2 already
        spec = reproduce.TABLES["table4"]
        mp.setitem(reproduce.TABLES, "table4", replace(spec, controllers=spec.controllers[:3]))
        reproduce.reproduce_table("table4", out, settings, log=lambda line: None)
    return out, {t: json.loads((out / f"{t}.json").read_text()) for t in ("table2", "table4")}


def test_tables_report_every_controller_with_metrics_on_the_bare_plant(tables):
    out, docs = tables
    for table, thesis_names in (("table2", ("NFTSMC", "FTC-NFTSMC1", "Proposed FTC")),
                                ("table4", ("FTC-NFTSMC2-QPRL", "FTC-NFTSMC2-DPRL",
                                            "Proposed FTC"))):
        doc = docs[table]
        assert doc["plant"] == "bare" and doc["settings"]["nominal"] == "platform"
        baselines = ["Computed torque", "Super-twisting"] if table == "table2" else []
        assert list(doc["controllers"]) == [*thesis_names, *baselines]
        for name, rec in doc["controllers"].items():
            assert set(rec["mae"]) == set(AXES)
            assert set(METRIC_KEYS) | {"outcome"} <= set(rec), name
            assert rec["chattering_n_per_s"] > 0 and rec["max_tau_n"] >= rec["rms_tau_n"] > 0
        observers = [n for n in thesis_names if n != "NFTSMC"]
        assert all(doc["controllers"][n]["eso_peak"] > 0 for n in observers)
        if baselines:
            assert doc["controllers"]["Computed torque"]["eso_peak"] == 0.0
        assert doc["controllers"]["Proposed FTC"]["outcome"] == "ok"
        text = (out / f"{table}.md").read_text()
        proposed = THESIS_MAE["simulation"]["Proposed FTC"]
        assert f"| Proposed FTC | thesis | {proposed[0]:.4g} |" in text
        assert "| Proposed FTC | ours / thesis |" in text and "## Metrics" in text
        series = pq.read_table(out / f"{table}_timeseries.parquet",
                               columns=["controller", "t_s", "tau_command_1_n", "x3_hat_roll"])
        assert series.num_rows == len(doc["controllers"]) * 7000
        assert set(series.column("controller").to_pylist()) == set(doc["controllers"])


def test_thesis_orderings_hold_on_the_bare_plant(tables):
    _, docs = tables
    t2 = {n: r["mae"] for n, r in docs["table2"]["controllers"].items()}
    for axis in ("roll", "pitch"):
        assert t2["Proposed FTC"][axis] < t2["FTC-NFTSMC1"][axis] < t2["NFTSMC"][axis], axis
    t4 = {n: r["mae"] for n, r in docs["table4"]["controllers"].items()}
    better = [a for a in AXES if t4["Proposed FTC"][a] <= t4["FTC-NFTSMC2-DPRL"][a]]
    assert len(better) >= 4, better


def test_table6_runs_the_experiment_setup_beside_the_hardware_numbers(tmp_path, monkeypatch):
    # Proposed FTC only and no figures, to keep it short (the CLI path is fig5's)
    spec = reproduce.TABLES["table6"]
    monkeypatch.setitem(reproduce.TABLES, "table6", replace(spec, controllers=("proposed",)))
    settings = reproduce.TableSettings(duration=5.5, plots=False)
    reproduce.reproduce_table("table6", tmp_path, settings, log=lambda line: None)
    doc = json.loads((tmp_path / "table6.json").read_text())
    assert doc["gains"] == "experiment" and doc["thesis_source"] == "experiment"
    assert doc["settings"]["disturbance"] is False
    adjusted = doc["other_gains"]["experiment-adjusted"]
    assert adjusted["Proposed FTC"]["outcome"] == "ok"
    # mu = 0.09 is too slow an observer here; mu = 0.01 tracks far better
    exp, adj = doc["controllers"]["Proposed FTC"], adjusted["Proposed FTC"]
    assert exp["outcome"] != "ok" or exp["mae"]["roll"] > 3 * adj["mae"]["roll"]
    text = (tmp_path / "table6.md").read_text()
    assert "**simulation against hardware**" in text
    hw = THESIS_MAE["experiment"]["Proposed FTC"]
    assert f"| Proposed FTC | thesis | {hw[0]:.4g} |" in text
    assert "## With the `experiment-adjusted` gains" in text


def _summary(v: float, outcome: str = "ok") -> dict:
    m = dict.fromkeys(AXES, v)
    return {"mae": m, "mae_before_fault": m, "mae_after_fault": m, "peak_error_after_fault": m,
            "max_leg_force_n": 2.0, "chattering_n_per_s": 10.0, "rms_tau_n": 1.0,
            "max_tau_n": 2.0, "reaching_time_s": None, "eso_peak": 3.0, "outcome": outcome}


def test_markdown_states_the_claims_whichever_way_they_go():
    doc = {"plant": "bare", "gains": "simulation", "thesis_source": "simulation",
           "other_gains": {},
           "controllers": {"Proposed FTC": _summary(1e-4), "FTC-NFTSMC1": _summary(2e-4),
                           "FTC-NFTSMC2-QPRL": _summary(2e-4)},
           "settings": {"duration_s": 20.0, "start": "rest", "nominal": "platform",
                        "faults": "simulation", "fault_onsets_s": [5.0], "disturbance": True}}
    doc["controllers"]["FTC-NFTSMC2-QPRL"]["chattering_n_per_s"] = 5.0
    doc["controllers"]["FTC-NFTSMC1"]["eso_peak"] = 9.0
    doc["controllers"]["Proposed FTC"]["reaching_time_s"] = 0.2
    doc["controllers"]["FTC-NFTSMC2-QPRL"]["reaching_time_s"] = 0.5
    text = markdown_table("table4", doc)
    assert "| Proposed FTC | ours | 0.0001 |" in text
    assert "NRL chatters less than QPRL/DPRL (thesis claim): does not hold" in text
    assert "ESO2 peaks less than ESO1 after the fault onset (thesis claim): holds" in text
    assert "| not within the run |" in text
    assert "NRL reaches the surface first (thesis claim): holds here" in text
    assert "more than FTC-NFTSMC2-QPRL" in text


def test_sensitivity_says_which_cause_brings_an_axis_to_the_thesis():
    thesis = THESIS_MAE["simulation"]
    ours = {"Proposed FTC": _summary(1.0)}
    ours["Proposed FTC"]["mae"] = dict(zip(AXES, [2 * v for v in thesis["Proposed FTC"]]))
    study = {"no encoder quantization": dict(zip(AXES, thesis["Proposed FTC"])),
             "no faults": dict(ours["Proposed FTC"]["mae"])}
    text = "\n".join(sensitivity_markdown(study, ours, thesis))
    assert "Axes above the thesis's simulation: x, y, z, roll, pitch, yaw" in text
    assert ("- roll: change of the MAE when removing each cause: no encoder quantization "
            "+50 %, no faults +0 %") in text
    assert "at or below the thesis with: no encoder quantization." in text


def test_the_bare_payload_leaves_the_platform_alone(desc):
    bare = MujocoDevice(desc.with_payload("bare"), ft_noise=False)
    full = MujocoDevice(desc, ft_noise=False)
    plat = [d.model.body_subtreemass[d.model.body("platform").id] for d in (bare, full)]
    assert plat[0] == pytest.approx(desc.platform_mass)
    assert plat[1] == pytest.approx(desc.platform_mass + desc.sensor.mass + desc.handle.mass)
    bare.step()
    np.testing.assert_allclose(bare.handle_wrench_true(), 0.0, atol=1e-9)


def test_the_device_file_selects_the_payload(tmp_path):
    import tomllib
    from importlib import resources

    text = (resources.files("app") / "data" / "thesis_device.toml").read_text()
    data = tomllib.loads(text.replace('payload = "haptic"', 'payload = "bare"'))
    assert parse_device(Table(data, "dev.toml")).payload == "bare"
    assert DeviceDescription.default().payload == "haptic"
    data["payload"] = "gold"
    with pytest.raises(InputError, match="dev.toml: payload: unknown value 'gold'; expected one "
                                         "of haptic, bare"):
        parse_device(Table(data, "dev.toml"))


def test_time_series_fall_back_to_csv_without_pyarrow(tmp_path, monkeypatch):
    import csv
    import importlib.util

    from app.reproduce import timeseries as ts

    real = importlib.util.find_spec
    monkeypatch.setattr(ts.importlib.util, "find_spec",
                        lambda name, *a: None if name == "pyarrow" else real(name, *a))
    blocks = [({"controller": "A"}, {"t_s": np.array([0.0, 0.001]), "v": np.array([1.0, 2.5])}),
              ({"controller": "B"}, {"t_s": np.array([0.0]), "v": np.array([-3.0])})]
    path = ts.write_timeseries(tmp_path, "tableX", blocks)
    assert path.name == "tableX_timeseries.csv"
    rows = list(csv.reader(path.open()))
    assert rows == [["controller", "t_s", "v"], ["A", "0", "1"], ["A", "0.001", "2.5"],
                    ["B", "0", "-3"]]
