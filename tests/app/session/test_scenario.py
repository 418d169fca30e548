import re
import subprocess
import sys

import pytest

from app.errors import InputError
from app.session.scenario import load_scenario, shipped_scenarios

GOOD = """
name = "t"
[controller]
name = "proposed"
preset = "simulation"
[faults]
preset = "haptic"
[world]
name = "open"
[operator]
type = "pilot"
careful = false
[run]
duration = 5.0
"""


def write(tmp_path, text, name="s.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_shipped_scenarios_all_load():
    names = shipped_scenarios()
    assert {"thesis-teleop", "careless-no-feedback", "compare-nftsmc"} <= set(names)
    for name in names:
        s = load_scenario(name)
        assert s.name == name


def test_a_good_file_parses(tmp_path):
    from app.session.scenario import PilotChoice

    s = load_scenario(write(tmp_path, GOOD))
    assert isinstance(s.operator, PilotChoice)
    assert (s.haptic.controller, s.haptic.faults.name, s.world, s.operator.config.careful) == (
        "proposed", "haptic", "open", False)


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace('name = "proposed"', 'name = "pid"'),
     r"controller\.name: unknown value 'pid'; expected one of nftsmc"),
    (lambda s: s.replace('preset = "haptic"', 'preset = "bad"'), r"faults\.preset: unknown value"),
    (lambda s: s.replace('[run]', '[run]\nspeed = 3'), r"run\.speed: unknown key"),
    (lambda s: s.replace('duration = 5.0', 'duration = -1.0'),
     r"run\.duration: must be in \[0.01, 3600\] s"),
    (lambda s: s.replace('type = "pilot"', 'type = "robot"'), r"operator\.type: unknown value"),
    (lambda s: s.replace('careful = false', 'careful = "no"'),
     r"operator\.careful: expected true or false"),
    (lambda s: s + '\n[controller.extra]\n', r"controller\.extra: unknown key"),
    (lambda s: s.replace('[world]', '[wrold]'), r"wrold: unknown key"),
    (lambda s: s.replace('type = "pilot"\ncareful = false', 'type = "replay"'),
     r"operator\.session: missing \(required\)"),
    (lambda s: s.replace('type = "pilot"\ncareful = false', 'type = "profile"'),
     r"operator\.csv: a profile needs"),
    (lambda s: s.replace('preset = "simulation"', 'preset = "simulation"\n'
                         '[controller.overrides]\nk9 = 1'),
     r"controller\.overrides\.k9: unknown gain"),
])
def test_bad_scenarios_name_the_key(tmp_path, edit, message):
    path = write(tmp_path, edit(GOOD))
    with pytest.raises(InputError, match=re.escape(str(path)) + ": " + message):
        load_scenario(path)


def test_bad_scenario_exits_2_with_one_line(tmp_path):
    path = write(tmp_path, GOOD.replace('name = "open"', 'name = "atlantis"'))
    for args in (["run", str(path), "--out", str(tmp_path / "o")],
                 ["run", str(tmp_path / "missing.toml"), "--out", str(tmp_path / "o")],
                 ["run", str(write(tmp_path, "x = ", "broken.toml")), "--out", str(tmp_path)]):
        out = subprocess.run([sys.executable, "-m", "app.cli", *args], capture_output=True,
                             text=True)
        assert out.returncode == 2, out.stderr
        assert out.stderr.count("\n") == 1 and "Traceback" not in out.stderr
    assert not (tmp_path / "o").exists()  # nothing written, nothing lost


def test_device_echo_and_hardware_bus_profile(tmp_path):
    """[device] echo and the [hardware] gaps reach open_device; a sim period too."""
    from app.session.build import _bus_settings

    f = tmp_path / "bus.toml"
    f.write_text('[device]\nbackend = "emulated"\necho = "on"\n'
                 '[hardware]\nwrite_gap_ms = 4\nturnaround_ms = 0.5\n')
    d = load_scenario(f).device
    assert _bus_settings(d) == {"echo": "on", "write_gap_ms": 4.0, "turnaround_ms": 0.5}
    f.write_text('[device]\nperiod = 0.0002\n')
    d = load_scenario(f).device
    assert d.period == 0.0002 and _bus_settings(d) == {}
    for bad, key in (('[device]\necho = "maybe"\n', "device.echo"),
                     ('[hardware]\nread_gap_ms = -1\n', "hardware.read_gap_ms"),
                     ('[hardware]\ngap = 1\n', "hardware.gap"),
                     ('[device]\nbackend = "emulated"\nperiod = 0.001\n', "device.period"),
                     ('[device]\nperiod = 0.5\n', "device.period")):
        f.write_text(bad)
        with pytest.raises(InputError, match=re.escape(key)):
            load_scenario(f)


def test_left_out_keys_take_the_defaults_of_the_configs_they_set(tmp_path):
    import dataclasses

    from app.haptics.build import HapticConfig
    from app.session.scenario import DeviceChoice, NoOperator, Scenario
    from app.teleop.feedback import FeedbackConfig
    from app.teleop.mapping import HandleMapping

    s = load_scenario(write(tmp_path, 'name = "empty"\n'))
    assert (s.haptic, s.feedback, s.mapping, s.device, s.operator) == (
        HapticConfig(), FeedbackConfig(), HandleMapping(), DeviceChoice(), NoOperator())
    assert dataclasses.replace(s, name=Scenario.name, source=Scenario.source) == Scenario()


def test_keys_reach_the_nested_configs(tmp_path):
    s = load_scenario(write(tmp_path, (GOOD + """
[feedback]
enabled = false
gain = 2.0
max_force = 5.0
influence_distance = 0.3
[mapping]
travel = 0.02
dead_zone = 0.2
expo = 2.0
""").replace('preset = "haptic"', 'preset = "haptic"\nstart = 3.0\ndisturbance = true')))
    f, m = s.feedback, s.mapping
    assert (f.enabled, f.max_force_n, f.influence_distance_m, s.feedback_gain) == (
        False, 5.0, 0.3, 2.0)
    assert (m.travel_x_m, m.travel_y_m, m.dead_zone, m.expo) == (0.02, 0.02, 0.2, 2.0)
    assert s.haptic.disturbance and s.haptic.faults.legs
    assert {(f.start, f.end) for f in s.haptic.faults.legs} == {(3.0, None)}
    assert s.duration == 5.0 and s.stop_at_goal and not s.record_mcap
