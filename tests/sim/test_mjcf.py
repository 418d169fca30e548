"""The MJCF is built with an XML library: names are escaped, and the model is unchanged."""

from __future__ import annotations

import dataclasses
import xml.etree.ElementTree as ET
from pathlib import Path

import mujoco
import numpy as np

from app.devices.description import DeviceDescription
from sim.mjcf import build_mjcf

# The thesis device's MJCF as the former string-formatting builder wrote it.
REFERENCE = Path(__file__).parent / "data" / "mjcf_thesis_device_string_built.xml"


def _compile(xml: str) -> mujoco.MjModel:
    return mujoco.MjModel.from_xml_string(xml)


def test_same_content_as_the_string_built_reference():
    new = ET.canonicalize(build_mjcf(DeviceDescription.default()), strip_text=True)
    old = ET.canonicalize(REFERENCE.read_text(), strip_text=True)
    assert new == old


def test_same_compiled_model_as_the_reference():
    a = _compile(build_mjcf(DeviceDescription.default()))
    b = _compile(REFERENCE.read_text())
    assert (a.nbody, a.njnt, a.nu, a.neq, a.nsensor) == (b.nbody, b.njnt, b.nu, b.neq, b.nsensor)
    for field in ("body_mass", "body_inertia", "body_pos", "jnt_range", "actuator_ctrlrange"):
        np.testing.assert_array_equal(getattr(a, field), getattr(b, field), err_msg=field)


def test_hostile_device_name_is_escaped():
    name = 'x" /><evil a="<&>\'\u00e9'
    desc = dataclasses.replace(DeviceDescription.default(), name=name)
    xml = build_mjcf(desc)
    assert ET.fromstring(xml).get("model") == name
    model = _compile(xml)
    assert model.nbody == 16


def test_export_mjcf_of_a_device_named_with_quotes_is_well_formed(tmp_path):
    from app.cli import main
    from tests.app.bad_inputs_support import edited, thesis_device, toml_dumps

    name = 'the "quoted" <device> & co'
    (tmp_path / "dev.toml").write_text(toml_dumps(edited(thesis_device(), "name", name)))
    assert main(["device", "check", str(tmp_path / "dev.toml")]) == 0
    out = tmp_path / "d.xml"
    assert main(["export-mjcf", str(out), "--device-file", str(tmp_path / "dev.toml")]) == 0
    assert ET.parse(out).getroot().get("model") == name
    assert _compile(out.read_text()).nbody == 16
