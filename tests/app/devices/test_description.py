import re
import subprocess
import sys
from importlib import resources

import pytest

from app.devices.description import DeviceDescription
from app.errors import InputError

SHIPPED = (resources.files("app") / "data" / "thesis_device.toml").read_text()


def write(tmp_path, text):
    p = tmp_path / "dev.toml"
    p.write_text(text)
    return p


def test_default_device_matches_the_thesis(desc):
    assert desc.platform_mass == 0.145
    assert desc.actuator.stroke == 0.0905 and desc.actuator.rated_force == 17.0
    assert desc.sensor.mass == 0.226
    assert desc.home_pose[2] == 0.26


@pytest.mark.parametrize("edit, message", [
    (lambda s: s.replace('mass = 0.145 ', ''), r"platform\.mass: missing \(required\)"),
    (lambda s: s.replace('stroke = 0.0905', 'stroke = "long"'),
     r"actuator\.stroke: expected a number, got a string 'long'"),
    (lambda s: s.replace('rated_force = 17.0', 'rated_force = -17.0'),
     r"actuator\.rated_force: must be in \(0, 10000\] N"),
    (lambda s: s.replace('home_pose = [0.0, 0.0, 0.26,', 'home_pose = [0.0, 0.0, 0.36,'),
     r"geometry\.home_pose: leg 1 would be .* mm long at home, outside the stroke"),
    (lambda s: s.replace('[ 0.129903811,  0.027000000, 0.0]', '[ 0.129903811, -0.027000000, 0.0]'),
     r"geometry\.base_joints: joints of legs 1 and 2 coincide"),
    (lambda s: s.replace('    [-0.088334591, -0.099000000, 0.0],\n', ''),
     r"geometry\.base_joints: expected 6 rows of 3 numbers, got 5"),
    (lambda s: s.replace('inertia = [2.96223e-4, 2.96223e-4, 5.88962e-4]',
                         'inertia = [1e-4, 1e-4, 5e-4]'),
     r"platform\.inertia: violates the triangle inequality"),
    (lambda s: s + '\n[extra]\nfoo = 1\n', r"extra: unknown key"),
    (lambda s: s.replace('[handle]', '[handle]\ncolour = "red"'), r"handle\.colour: unknown key"),
    (lambda s: s.replace('name = "thesis-stewart"', 'name = "x"\n[[oops'), r"not valid TOML"),
])
def test_bad_device_files_name_the_file_key_and_reason(tmp_path, edit, message):
    path = write(tmp_path, edit(SHIPPED))
    with pytest.raises(InputError, match=re.escape(str(path)) + ": " + message):
        DeviceDescription.from_file(path)


def test_singular_geometry_is_rejected(tmp_path):
    # Pairs facing pairs, all legs vertical: the platform can turn about z freely.
    text = SHIPPED
    start = text.index("platform_joints = [")
    end = text.index("]\nhome_pose")
    base = text[text.index("base_joints = [") + len("base_joints = "):text.index("]\n# Platform")]
    path = write(tmp_path, text[:start] + "platform_joints = " + base + text[end:]
                 .replace("mid_stroke_length = 0.269785", "mid_stroke_length = 0.26"))
    with pytest.raises(InputError, match="singular at home"):
        DeviceDescription.from_file(path)


def test_missing_file_and_cli_exit_code(tmp_path):
    with pytest.raises(InputError, match="file not found"):
        DeviceDescription.from_file(tmp_path / "nope.toml")
    bad = write(tmp_path, SHIPPED.replace('mass = 0.145 ', ''))
    out = subprocess.run([sys.executable, "-m", "app.cli", "export-mjcf", str(tmp_path / "x.xml"),
                          "--device-file", str(bad)], capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().count("\n") == 0 and "platform.mass: missing" in out.stderr
    assert "Traceback" not in out.stderr


def test_export_mjcf_writes_a_loadable_model(tmp_path):
    import mujoco

    out = subprocess.run([sys.executable, "-m", "app.cli", "export-mjcf", str(tmp_path / "d.xml")],
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    model = mujoco.MjModel.from_xml_path(str(tmp_path / "d.xml"))
    assert (model.nu, model.neq, model.nv) == (6, 6, 24)
