"""web_assets meshes: they load in trimesh, match the device description to 1 mm, are what
make_meshes.py makes today, and the scene finds them through importlib.resources."""

from __future__ import annotations

import importlib.util
import io
import json
from pathlib import Path

import numpy as np
import pytest
import trimesh

from app.devices.parts import (
    BASE_THICKNESS_M,
    HOUSING_DEPTH_M,
    HOUSING_WIDTH_M,
    PLATFORM_THICKNESS_M,
    ROBOT_HEIGHT_M,
    DeviceParts,
)
from app.scene.assets import MESHES, asset_bytes, mesh_bytes, mesh_device_name

MM = 1e-3
ROOT = Path(__file__).resolve().parents[3]


def load(name: str) -> trimesh.Trimesh:
    return trimesh.load(io.BytesIO(mesh_bytes(name)), file_type="glb", force="mesh")


@pytest.fixture(scope="module")
def parts(desc):
    return DeviceParts.of(desc)


def test_every_mesh_loads_as_a_closed_solid():
    for name in MESHES:
        mesh = load(name)
        assert len(mesh.faces) > 10 and mesh.is_watertight, name


def test_plates_follow_the_joints(desc, parts):
    base, platform = load("base_plate"), load("platform")
    for mesh, joints, z in ((base, desc.base_joints, (-BASE_THICKNESS_M, 0.0)),
                            (platform, desc.platform_joints, (0.0, PLATFORM_THICKNESS_M))):
        assert np.allclose(mesh.bounds[:, 2], z, atol=MM)
        # every joint sits on the plate, PLATE_MARGIN_M inside its outline
        outline = parts.base_outline if mesh is base else parts.platform_outline
        assert np.allclose(mesh.bounds[0, :2], outline.min(axis=0), atol=MM)
        assert np.allclose(mesh.bounds[1, :2], outline.max(axis=0), atol=MM)
        assert np.all(np.abs(joints[:, :2]).max(axis=0) < np.abs(mesh.bounds[:, :2]).max(axis=0))


def test_housing_and_rod_cover_the_stroke(desc, parts):
    housing, rod = load("housing"), load("rod")
    a = desc.actuator
    assert housing.extents[2] == pytest.approx(parts.housing_length, abs=MM)
    assert housing.extents[:2] == pytest.approx((HOUSING_WIDTH_M, HOUSING_DEPTH_M), abs=MM)
    assert rod.extents[2] == pytest.approx(parts.rod_length, abs=MM)
    # shortest leg: the rod end shows; longest leg: the rod still reaches into the housing
    assert a.min_length - parts.housing_length > 0.01
    assert parts.housing_length + parts.rod_length > a.max_length + 0.01


def test_sensor_and_handle_sizes(desc, parts):
    sensor, handle = load("sensor"), load("handle")
    assert sensor.extents[0] == pytest.approx(0.080, abs=MM)      # RFT80: 80 mm
    # the sensor sits on the platform plate and ends at the sensing site
    assert PLATFORM_THICKNESS_M + sensor.extents[2] == pytest.approx(desc.sensor.height,
                                                                      abs=MM)
    assert handle.extents[2] == pytest.approx(parts.handle_length, abs=MM)


def test_robot_is_burger_sized():
    robot = load("robot")
    assert robot.extents[2] == pytest.approx(ROBOT_HEIGHT_M, abs=MM)
    assert 0.13 < robot.extents[0] < 0.2 and 0.13 < robot.extents[1] < 0.2


def test_committed_meshes_are_what_make_meshes_makes(desc, tmp_path):
    spec = importlib.util.spec_from_file_location("make_meshes",
                                                  ROOT / "web_assets" / "make_meshes.py")
    make = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(make)
    paths = make.build(desc, tmp_path)
    assert sorted(paths) == sorted(MESHES)
    for name, path in paths.items():
        assert path.read_bytes() == mesh_bytes(name), f"{name}: rerun web_assets/make_meshes.py"
    assert mesh_device_name() == desc.name


def test_other_assets_are_there():
    layout = json.loads(asset_bytes("foxglove_layout.json"))
    panels = layout["configById"]
    assert any(p.get("topicPath") == "/device/safety" for p in panels.values())
    assert b"<svg" in asset_bytes("logo.svg")
