"""Model estimation on the MuJoCo device with encoder noise: the mass moves with the handle,
and Proposed FTC with the estimated model tracks Table 9's operator as with `identified`."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from app.cli import main
from app.errors import InputError
from app.model.model_file import load_model

DEVICE = Path(__file__).resolve().parents[3] / "app" / "data" / "thesis_device.toml"
HEAVIER_BY = 0.2  # [kg]


def _heavier_handle(tmp_path: Path) -> Path:
    text = DEVICE.read_text()
    head, handle = text.split("[handle]", 1)
    m = re.search(r"mass = ([0-9.]+)", handle)
    handle = handle.replace(m.group(0), f"mass = {float(m.group(1)) + HEAVIER_BY:.6g}", 1)
    path = tmp_path / "heavy.toml"
    path.write_text(head + "[handle]" + handle)
    return path


@pytest.fixture(scope="module")
def models(tmp_path_factory) -> dict:
    tmp = tmp_path_factory.mktemp("identify")
    out = {}
    for name, device_file in (("base", None), ("heavy", _heavier_handle(tmp))):
        path = tmp / f"{name}.toml"
        args = ["identify", "--device", "sim", "--out", str(path), "--duration", "10",
                "--encoder-noise", "0.5", "--seed", "3"]
        if device_file:
            args += ["--device-file", str(device_file)]
        assert main(args) == 0
        out[name] = path
    return out


def test_model_file_has_estimates_with_standard_errors(models):
    text = models["base"].read_text()
    for key in ("mass", "com", "inertia"):
        assert re.search(rf"^{key} = ", text, re.M) and re.search(rf"^{key}_std = ", text, re.M)
    m = load_model(models["base"])
    assert 0 < m.mass_std < 0.05 * m.mass and m.samples > 100
    assert all(v > 0 for v in m.inertia[:3])


def test_estimated_mass_follows_the_handle_mass(models):
    base, heavy = load_model(models["base"]), load_model(models["heavy"])
    assert abs((heavy.mass - base.mass) - HEAVIER_BY) < 0.1 * HEAVIER_BY
    assert heavy.com[2] > base.com[2]   # the handle sits above the platform


def test_estimated_model_tracks_table9_like_identified(models):
    from app.reproduce.table9 import Table9Settings, run_one

    runs = {nominal: run_one("proposed", "simulation", Table9Settings(
        duration=12.0, nominal=nominal, nominal_file=f)).summary()
        for nominal, f in (("identified", None), ("estimated", str(models["base"])))}
    for axis in ("mae_x", "mae_y"):
        assert runs["estimated"]["outcome"] == "ok"
        assert abs(runs["estimated"][axis] - runs["identified"][axis]) \
            < 0.1 * runs["identified"][axis]


def test_bad_model_file_names_the_key(tmp_path):
    f = tmp_path / "m.toml"
    f.write_text("mass = 0.4\ncom = [0, 0]\ninertia = [1e-3, 1e-3, 1e-3]\n")
    with pytest.raises(InputError, match="m.toml: com: expected 3 numbers"):
        load_model(f)
    with pytest.raises(InputError, match="needs nominal_file"):
        load_model(None)


def test_identify_bad_duration_exits_2(tmp_path, capsys):
    for bad in ("1", "1e9", "nan"):
        assert main(["identify", "--out", str(tmp_path / "m.toml"), "--duration", bad]) == 2
        assert "--duration must be in (3, 3600] s" in capsys.readouterr().err
    assert main(["identify", "--out", str(tmp_path / "m.toml"), "--seed", "-1"]) == 2
    assert "--seed: must be an integer in [0, " in capsys.readouterr().err
    assert not (tmp_path / "m.toml").exists()


def test_scenario_and_reproduce_take_the_estimated_model(models, tmp_path, capsys):
    from app.devices.description import DeviceDescription
    from app.haptics.build import HapticConfig, build_controller
    from app.session.scenario import parse_scenario
    from sim.table import load_toml

    f = tmp_path / "s.toml"
    f.write_text(f'[controller]\nname = "proposed"\nnominal = "estimated"\n'
                 f'nominal_file = "{models["base"]}"\n')
    sc = parse_scenario(load_toml(f), base=tmp_path)
    assert sc.haptic.nominal == "estimated" and sc.haptic.nominal_file == str(models["base"])
    config = HapticConfig(nominal=sc.haptic.nominal, nominal_file=sc.haptic.nominal_file)
    controller = build_controller(DeviceDescription.default(), config, 1e-3)
    M = controller.dynamics.terms([0, 0, 0.26, 0, 0, 0], [0] * 6)[0]
    assert abs(M[0, 0] - load_model(models["base"]).mass) < 0.1
    f.write_text('[controller]\nname = "proposed"\nnominal = "estimated"\n')
    with pytest.raises(InputError, match="nominal_file"):
        parse_scenario(load_toml(f), base=tmp_path)
    assert main(["reproduce", "table2", "--out", str(tmp_path / "r"), "--nominal",
                 "estimated"]) == 2
    assert "--nominal-file goes with --nominal estimated" in capsys.readouterr().err
