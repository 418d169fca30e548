"""The first-order servo stand-in: rate limit, clamp, force off, force limit."""

from __future__ import annotations

import numpy as np

from drivers.emulators.plant import ServoPlant


def test_servo_plant_approaches_the_goal_at_most_at_the_speed_limit():
    plant = ServoPlant(2, 0.2, 0.3, tau_s=0.01)
    plant.set_goal(0, 0.29, 0.05, 60.0)
    plant.set_goal(1, 0.1, 0.05, 60.0)  # clamped to the stroke
    plant.step(0.1)
    np.testing.assert_allclose(plant.lengths_m() - 0.25, [0.005, -0.005])
    for _ in range(200):
        plant.step(0.01)
    np.testing.assert_allclose(plant.lengths_m(), [0.29, 0.2])


def test_force_off_freezes_and_reports_no_force():
    plant = ServoPlant(1, 0.2, 0.3)
    plant.set_goal(0, 0.3, 0.05, 10.0)
    assert plant.leg_forces_n()[0] == 10.0  # clipped to the force limit
    plant.set_force_enabled(0, False)
    plant.step(0.1)
    assert plant.lengths_m()[0] == 0.25 and plant.leg_forces_n()[0] == 0.0
