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
    s = load_scenario(write(tmp_path, GOOD))
    assert (s.controller, s.faults.name, s.world, s.operator.type, s.operator.careful) == (
        "proposed", "haptic", "open", "pilot", False)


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
