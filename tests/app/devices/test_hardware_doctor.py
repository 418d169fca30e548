"""`haptic-teleop hw doctor` against the emulators: all ok on a healthy device, and the
expected line for an absent ID, a wrong baud rate, a silent sensor, an echoing adapter,
a port in use, a too-short gap on a strict bus and a calibration that does not fit."""

from __future__ import annotations

import json

import pytest
import serial

from app import cli
from app.devices.description import DeviceDescription
from app.devices.hardware_calibration import write_calibration
from drivers.calibration import LegCalibration
from drivers.emulators.hardware import EmulatedHardware
from drivers.emulators.plant import ServoPlant

ACT = DeviceDescription.default().actuator
TRUTHS = [LegCalibration(leg, leg + 1, 5 + 3 * leg, 4090 - 2 * leg, ACT.min_length,
                         ACT.max_length) for leg in range(6)]


def emulated(**kwargs):
    plant = ServoPlant(6, ACT.min_length, ACT.max_length, tau_s=0.005)
    return EmulatedHardware(plant, truths=TRUTHS, **kwargs)


@pytest.fixture
def hw():
    with emulated() as hw:
        yield hw


@pytest.fixture
def calibration(tmp_path):
    path = tmp_path / "cal.toml"
    write_calibration(path, TRUTHS, "thesis-stewart", "/dev/ttyUSB0")
    return str(path)


def doctor(hw, capsys, *extra):
    code = cli.main(["hw", "doctor", "--actuators", hw.actuator_port, "--ft", hw.sensor_port,
                     "--noise-s", "0.3", "--json", *extra])
    out = capsys.readouterr()
    report = json.loads(out.out) if code in (0, 1) else None
    return code, report, out.err


def line(report, name):
    return next(c for c in report["checks"] if c["name"] == name)


@pytest.mark.realtime  # the frame rate and the gap scan's replies are wall-clock figures
def test_a_healthy_emulated_device_is_all_ok(hw, capsys, calibration):
    code, report, _ = doctor(hw, capsys, "--calibration", calibration)
    assert code == 0 and report["ok"]
    assert [c["name"] for c in report["checks"] if c["level"] != "ok"] == []
    names = {c["name"] for c in report["checks"]}
    assert {"actuator port", "echo", "round trip", "gaps", "calibration", "sensor port",
            "sensor", "sensor settings", "sensor overloads", "sensor stream"} <= names
    assert {f"actuator {i}" for i in range(1, 7)} <= names
    figures = report["figures"]
    assert figures["echo"] is False and figures["round_trip_ms"] > 0
    assert figures["control_rate_hz"] == pytest.approx(9.6, abs=0.1)  # the manual's gaps
    assert figures["suggested"]["control_rate_hz"] > figures["control_rate_hz"]


def test_an_absent_id_fails_its_line(hw, capsys):
    code, report, _ = doctor(hw, capsys, "--ids", "1-7")
    assert code == 1
    assert line(report, "actuator 7")["level"] == "fail"
    assert "no answer" in line(report, "actuator 7")["detail"]
    assert line(report, "actuator 6")["level"] == "ok"
    assert "firmware v2.1" in line(report, "actuator 6")["detail"]


def test_a_wrong_baud_rate_names_the_right_one(hw, capsys):
    code, report, _ = doctor(hw, capsys, "--baud", "115200")
    assert code == 1
    baud = line(report, "baud")
    assert baud["level"] == "fail" and "answers at 57600 bps" in baud["detail"]
    assert baud["fix"] == "use --baud 57600"
    assert not any(c["name"].split()[-1].isdigit() for c in report["checks"])


def test_a_silent_sensor_fails_its_line(hw, capsys):
    hw.sensor.faults.drop_next(10**6)
    code, report, _ = doctor(hw, capsys)
    assert code == 1
    sensor = line(report, "sensor")
    assert sensor["level"] == "fail" and "no answer at 115200 bps" in sensor["detail"]
    assert line(report, "actuator 1")["level"] == "ok"


def test_an_echoing_adapter_is_detected_and_used(capsys):
    with emulated(echo=True) as hw:
        code, report, _ = doctor(hw, capsys)
    echo = line(report, "echo")
    assert echo["level"] == "warn" and echo["detail"].startswith("echo detected")
    assert "using --echo on" in echo["fix"]
    assert all(line(report, f"actuator {i}")["level"] == "ok" for i in range(1, 7))
    assert report["figures"]["echo"] is True


def test_echo_off_on_an_echoing_adapter_fails_with_the_fix(capsys):
    with emulated(echo=True) as hw:
        code, report, _ = doctor(hw, capsys, "--echo", "off")
    assert code == 1 and line(report, "echo")["fix"] == "use --echo on or auto"


def test_a_port_in_use_and_a_missing_port(hw, capsys):
    with serial.Serial(hw.sensor_port, exclusive=True):
        code, report, _ = doctor(hw, capsys)
    assert code == 1
    port = line(report, "sensor port")
    assert port["level"] == "fail" and "in use" in port["detail"] and "fuser" in port["fix"]
    code = cli.main(["hw", "doctor", "--actuators", "/dev/no-such-port", "--ft", hw.sensor_port,
                     "--noise-s", "0.3", "--json"])
    report = json.loads(capsys.readouterr().out)
    assert code == 1 and "no such device" in line(report, "actuator port")["detail"]


def test_a_calibration_of_another_device_fails(hw, capsys, tmp_path):
    other = [LegCalibration(leg, leg + 1, 3000, 4000, ACT.min_length, ACT.max_length)
             for leg in range(6)]
    path = tmp_path / "other.toml"
    write_calibration(path, other, "thesis-stewart", "/dev/ttyUSB9")
    code, report, _ = doctor(hw, capsys, "--calibration", str(path))
    cal = line(report, "calibration")
    assert code == 1 and cal["level"] == "fail" and "calibrated 3000..4000" in cal["detail"]
    assert "hw calibrate" in cal["fix"]


def test_stroke_limits_that_clip_the_calibration_warn(hw, capsys, calibration):
    from drivers import ir_protocol as ir

    hw.bus.actuator(2)._poke(ir.LONG_STROKE_LIMIT, 3686)  # the 27 mm models' default
    code, report, _ = doctor(hw, capsys, "--calibration", calibration)
    two = line(report, "actuator 2")
    assert two["level"] == "warn" and "clip the calibrated 8..4088" in two["detail"]
    assert line(report, "actuator 1")["level"] == "ok"


@pytest.mark.realtime
def test_a_too_short_gap_on_a_strict_bus_is_detected(capsys):
    with emulated(min_gap_s=0.005) as hw:  # drops what comes < 3 ms after (2 ms tolerance)
        code, report, _ = doctor(hw, capsys, "--write-gap-ms", "1", "--read-gap-ms", "1")
    gaps = line(report, "gaps")
    assert gaps["level"] == "warn" and "shorter than the bus tolerates" in gaps["detail"]
    assert 2.0 <= report["figures"]["shortest_lossless_gap_ms"] <= 5.0
    assert report["figures"]["suggested"]["read_gap_ms"] >= 3.0


@pytest.mark.parametrize("extra", [["--noise-s", "0"], ["--ft-baud", "12345"],
                                   ["--write-gap-ms", "-1"], ["--echo", "maybe"]])
def test_bad_arguments_are_exit_code_2(hw, capsys, extra):
    with pytest.raises(SystemExit) if extra[0] == "--echo" else _nothing():
        code = cli.main(["hw", "doctor", "--actuators", hw.actuator_port, "--ft",
                         hw.sensor_port, *extra])
        assert code == 2
    err = capsys.readouterr().err
    assert err.strip().count("\n") == 0 and extra[0].lstrip("-").split("-")[0] in err


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False
