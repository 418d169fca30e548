"""The MuJoCo plant: each leg a position servo with the MightyZap's speed and force limits,
and the real driver stack reading it through the emulators."""

from __future__ import annotations

import numpy as np
import pytest

from app.devices.description import DeviceDescription
from drivers import mightyzap_model as mz
from drivers.calibration import LegCalibration
from drivers.emulators.mightyzap_bus import MightyZapBusEmulator
from drivers.emulators.mujoco_plant import MujocoPlant
from drivers.emulators.plant import LockedPlant
from drivers.emulators.rft80 import Rft80Emulator
from drivers.mightyzap import MightyZapBus
from drivers.rft import RftSensor


@pytest.fixture(scope="module")
def desc():
    return DeviceDescription.default()


def test_holds_position_against_gravity(desc):
    plant = MujocoPlant(desc, ft_noise=False)
    x0 = plant.lengths_m()
    plant.step(0.5)
    np.testing.assert_allclose(plant.lengths_m(), x0, atol=2e-5)  # < 1 count (22 µm)


def test_moves_to_the_goal_at_the_speed_limit(desc):
    plant = MujocoPlant(desc, ft_noise=False)
    x0 = plant.lengths_m()
    speed = mz.speed_mps(512)
    for leg in range(6):
        plant.set_goal(leg, x0[leg] + 0.01, speed, mz.stall_force_n(800))
    top = 0.0
    for _ in range(100):
        plant.step(0.005)
        top = max(top, float(np.abs(plant.velocities_mps()).max()))
    np.testing.assert_allclose(plant.lengths_m(), x0 + 0.01, atol=5e-5)
    assert speed * 0.9 < top < speed * 1.15


def test_goal_current_caps_the_force_and_force_off_yields(desc):
    plant = MujocoPlant(desc, ft_noise=False)
    x0 = plant.lengths_m()
    for leg in range(6):
        plant.set_goal(leg, x0[leg], mz.NO_LOAD_SPEED_MPS, mz.stall_force_n(100))  # 8 N
    plant.apply_handle_wrench([0, 0, -200.0, 0, 0, 0])  # far more than 6 x 8 N
    plant.step(0.1)
    assert np.all(plant.lengths_m() < x0 - 0.005)
    np.testing.assert_allclose(np.abs(plant.leg_forces_n()), 8.0)
    plant.apply_handle_wrench(np.zeros(6))
    for leg in range(6):
        plant.set_force_enabled(leg, False)
    plant.step(0.01)
    np.testing.assert_array_equal(plant.leg_forces_n(), 0.0)


def test_driver_stack_reads_the_mujoco_device(desc):
    plant = LockedPlant(MujocoPlant(desc, ft_noise=False))
    truths = [LegCalibration.nominal(i, i + 1, desc.actuator.min_length,
                                     desc.actuator.max_length) for i in range(6)]
    with MightyZapBusEmulator(plant, truths=truths) as zap, Rft80Emulator(plant) as ft:
        bus = MightyZapBus(zap.path, timeout_s=0.05)
        sensor = RftSensor(ft.path, timeout_s=0.1)
        home = bus.present_positions(range(1, 7))
        assert home == [truths[0].counts(desc.actuator.mid_stroke_length)] * 6
        bus.sync_goal_positions({i: home[0] + 200 for i in range(1, 7)})
        bus.ping(1)
        plant.step(0.5)
        assert all(abs(p - home[0] - 200) <= 2 for p in bus.present_positions(range(1, 7)))
        wrench = sensor.read_once().wrench
        weight = desc.handle.mass * 9.81
        assert wrench[2] == pytest.approx(-weight, abs=0.03)  # the handle's weight
        bus.close()
        sensor.close()
