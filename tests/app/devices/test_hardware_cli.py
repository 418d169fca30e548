"""`haptic-teleop hw ...` against the emulators: scan, sensor, calibrate (recovering the
emulator's per-unit counts map), emulate, and bad input as exit code 2."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from app import cli
from app.devices.description import DeviceDescription
from app.devices.hardware_calibration import read_calibration
from app.errors import InputError
from drivers import ir_protocol as ir
from drivers.calibration import LegCalibration
from drivers.emulators.hardware import EmulatedHardware
from drivers.emulators.plant import ServoPlant
from drivers.mightyzap import MightyZapBus

ROOT = Path(__file__).resolve().parents[3]  # the repository: tests/app/devices/ is 3 levels down
ACT = DeviceDescription.default().actuator
# Each emulated unit's potentiometer ends a little off the nominal 0 / 4095.
TRUTHS = [LegCalibration(leg, leg + 1, 5 + 3 * leg, 4090 - 2 * leg, ACT.min_length,
                         ACT.max_length) for leg in range(6)]


@pytest.fixture
def hw():
    plant = ServoPlant(6, ACT.min_length, ACT.max_length, tau_s=0.005)
    plant.wrench = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    with EmulatedHardware(plant, truths=TRUTHS, clock_period_s=0.002) as hw:
        yield hw


def run(argv, capsys):
    code = cli.main(argv)
    out = capsys.readouterr()
    return code, out.out, out.err


def test_scan_lists_id_position_voltage(hw, capsys):
    code, out, _ = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "0-8",
                        "--json"], capsys)
    assert code == 0
    found = json.loads(out)["actuators"]
    assert [a["id"] for a in found] == [1, 2, 3, 4, 5, 6]
    assert all(a["voltage"] == 12.0 for a in found)
    assert [a["position"] for a in found] == [t.counts(ACT.mid_stroke_length) for t in TRUTHS]
    code, out, _ = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "1-2"], capsys)
    assert code == 0 and "2 actuator(s)" in out and "12.0V" in out


@pytest.mark.parametrize("echo", ["auto", "on"])
def test_scan_on_an_echoing_bus_finds_exactly_the_ids_with_their_positions(capsys, echo):
    plant = ServoPlant(6, ACT.min_length, ACT.max_length)
    with EmulatedHardware(plant, truths=TRUTHS, echo=True) as hw:
        code, out, err = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "0-9",
                              "--echo", echo, "--timeout", "0.1", "--json"], capsys)
    assert code == 0, err
    report = json.loads(out)
    assert report["echo"] is True
    assert [a["id"] for a in report["actuators"]] == [1, 2, 3, 4, 5, 6]
    assert [a["position"] for a in report["actuators"]] == \
        [t.counts(ACT.mid_stroke_length) for t in TRUTHS]
    assert not any(a["overload"] or a["voltage_error"] for a in report["actuators"])


def test_scan_prints_the_control_rate_of_the_gap_profile(hw, capsys):
    code, out, _ = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "1-6",
                        "--timeout", "0.2"], capsys)
    assert code == 0 and "control rate with 6: 9.6 Hz" in out and "no echo" in out
    code, out, _ = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "1-6",
                        "--timeout", "0.2", "--write-gap-ms", "0", "--read-gap-ms", "0",
                        "--json"], capsys)
    assert json.loads(out)["rate_hz"] == pytest.approx(29.3, abs=0.1)
    code, _, err = run(["hw", "scan", "--actuators", hw.actuator_port, "--read-gap-ms",
                        "5000"], capsys)
    assert code == 2 and "read_gap_ms 5000" in err


def test_an_echo_off_scan_of_an_echoing_bus_fails_with_the_fix(capsys):
    plant = ServoPlant(6, ACT.min_length, ACT.max_length)
    with EmulatedHardware(plant, truths=TRUTHS, echo=True) as hw:
        code, _, err = run(["hw", "scan", "--actuators", hw.actuator_port, "--ids", "1-3",
                            "--echo", "off", "--timeout", "0.1"], capsys)
    assert code == 1 and "--echo on" in err and err.count("\n") == 1


def test_sensor_prints_identity_and_readings(hw, capsys):
    code, out, _ = run(["hw", "sensor", "--ft", hw.sensor_port, "--samples", "2", "--json"],
                       capsys)
    info = json.loads(out)
    assert code == 0 and info["model"] == "RFT80-6A01" and info["rate_hz"] == 200
    assert info["readings"][0]["wrench"] == [1.0, 2.0, 3.0, 0.1, 0.2, 0.3]


def test_calibrate_recovers_each_units_counts(hw, capsys, tmp_path):
    out_file = tmp_path / "cal.toml"
    code, out, err = run(["hw", "calibrate", "--actuators", hw.actuator_port, "--out",
                          str(out_file), "--speed", "1023", "--settle-timeout", "10"], capsys)
    assert code == 0, err
    legs = read_calibration(out_file)
    assert [(c.counts_min, c.counts_max) for c in legs] == \
        [(t.counts_min, t.counts_max) for t in TRUTHS]
    assert legs[0].length_min_m == pytest.approx(ACT.min_length, abs=1e-6)
    bus = MightyZapBus(hw.actuator_port, timeout_s=0.05)
    assert bus.read_register(1, ir.GOAL_POSITION) == 2047  # left at mid-stroke
    bus.close()


def test_bad_calibration_files_are_input_errors(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('format = "haptic-teleop/actuator-calibration/1"\n'
                   "[[actuator]]\nleg = 1\nid = 1\ncounts_min = 10\ncounts_max = 5\n"
                   "length_min = 0.2\nlength_max = 0.3\n")
    with pytest.raises(InputError, match=r"bad.toml: actuator\[0\].*counts_max 5"):
        read_calibration(bad)
    with pytest.raises(InputError, match="file not found"):
        read_calibration(tmp_path / "none.toml")


@pytest.mark.parametrize("argv", [
    ["hw", "scan", "--actuators", "/dev/no-such-port"],
    ["hw", "sensor", "--ft", "/dev/no-such-port"],
    ["hw", "calibrate", "--actuators", "/dev/no-such-port", "--out", "x.toml"],
])
def test_missing_port_is_exit_code_2_with_one_line(argv, capsys):
    code, _, err = run(argv, capsys)
    assert code == 2
    assert err.strip().count("\n") == 0 and "/dev/no-such-port" in err


def test_silent_bus_is_a_device_error_not_a_crash(hw, capsys, tmp_path):
    hw.bus.faults.drop_next(100)
    code, _, err = run(["hw", "calibrate", "--actuators", hw.actuator_port, "--out",
                        str(tmp_path / "c.toml")], capsys)
    assert code == 1 and "ID 1" in err and "no reply" in err
    assert not (tmp_path / "c.toml").exists()


def test_emulate_prints_ports_and_stops_on_ctrl_c():
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([sys.executable, "-m", "app.cli", "hw", "emulate", "--plant",
                             "servo"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, env=env, cwd=ROOT)
    try:
        ports = {}
        for _ in range(3):
            words = proc.stdout.readline().split()
            ports[words[0]] = words[1]
        bus = MightyZapBus(ports["actuators"], timeout_s=0.2)
        assert bus.scan(range(1, 8)) == [1, 2, 3, 4, 5, 6]
        bus.close()
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=10) == 0


GOOD_LEG = {"leg": 1, "id": 1, "counts_min": 5, "counts_max": 4090,
            "length_min": ACT.min_length, "length_max": ACT.max_length}


def _calibration_text(**changes) -> str:
    lines = ['format = "haptic-teleop/actuator-calibration/1"']
    for leg in range(1, 7):
        values = {**GOOD_LEG, "leg": leg, "id": leg, **(changes if leg == 2 else {})}
        lines += ["[[actuator]]"] + [f"{k} = {v}" for k, v in values.items()]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("content, words", [
    (_calibration_text(id=300), ["actuator[1].id", "300", "[0, 253]"]),
    (_calibration_text(length_min=224.5), ["actuator[1]", "length_min", "224.5",
                                            "millimetres", "0.2245"]),
    (_calibration_text(length_max=315.0), ["length_max", "315", "millimetres"]),
    (_calibration_text(length_min=5.0), ["length_min", "5"]),
    (_calibration_text(counts_max=5000), ["counts_max", "5000", "4095]"]),
    (_calibration_text(length_min=0.1, length_max=0.2), ["length_min", "0.1", "stroke end"]),
    (_calibration_text().encode("utf-8").replace(b"format", b"f\xe9rmat"), ["not UTF-8"]),
], ids=["id-300", "mm-min", "mm-max", "5-m", "counts-5000", "other-device", "latin-1"])
def test_bad_calibration_files_give_one_line_and_exit_2(tmp_path, capsys, content, words):
    path = tmp_path / "cal.toml"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    code, out, err = run(["hw", "doctor", "--actuators", "/dev/null", "--ft", "/dev/null",
                          "--calibration", str(path)], capsys)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and "Traceback" not in err and str(path) in err
    for word in words:
        assert word in err, err
    with pytest.raises(InputError):
        read_calibration(path, (ACT.min_length, ACT.max_length))


def test_a_good_calibration_file_reads_back(tmp_path):
    path = tmp_path / "cal.toml"
    path.write_text(_calibration_text())
    legs = read_calibration(path, (ACT.min_length, ACT.max_length))
    assert [c.device_id for c in legs] == [1, 2, 3, 4, 5, 6]
    assert legs[1].length_m(5) == pytest.approx(ACT.min_length)
