import numpy as np
import pytest

from sim.mujoco_device import MujocoDevice
from sim.rotation import rotation
from tests.conftest import thesis_trajectory


@pytest.fixture
def plant(desc):
    return MujocoDevice(desc, ft_noise=False)


def test_plant_leg_lengths_equal_inverse_kinematics_of_its_pose(plant, geometry):
    rng = np.random.default_rng(0)
    for _ in range(10):
        x = geometry.home + rng.uniform(-1, 1, 6) * np.array([0.015, 0.015, 0.015, 0.1, 0.1, 0.1])
        plant.reset(x)
        np.testing.assert_allclose(plant.pose(), x, atol=1e-12)
        np.testing.assert_allclose(plant.leg_lengths(), geometry.leg_lengths(x), atol=1e-12)
        assert plant.loop_closure_error() < 1e-9
        for _ in range(20):  # and stay equal while it moves
            plant.set_leg_forces(rng.uniform(-2, 2, 6))
            plant.step()
        np.testing.assert_allclose(plant.leg_lengths(), geometry.leg_lengths(plant.pose()),
                                   atol=2e-6)


def test_encoder_quantizes_to_4096_counts_over_the_stroke(plant, desc):
    step = desc.actuator.stroke / 4095
    plant.reset()
    err = plant.read_leg_lengths() - plant.leg_lengths()
    assert np.all(np.abs(err) <= step / 2 + 1e-12)
    counts = (plant.read_leg_lengths() - desc.actuator.min_length) / step
    np.testing.assert_allclose(counts, np.rint(counts), atol=1e-6)


def test_ft_sensor_reads_a_known_handle_wrench(desc, geometry):
    """A hand pushing the handle with [f; 0] at the handle COM reads +f in the sensor frame and the
    torque (0, 0, h) x f about the sensing site; the platform is held still by a PD on the legs."""
    plant = MujocoDevice(desc, ft_noise=False)
    pose = geometry.home + np.array([0, 0, 0, 0.0, 0.0, np.pi / 6])  # sensor frame turned 30 deg
    plant.reset(pose)
    push = np.array([1.0, -0.5, 0.3])
    target = geometry.leg_lengths(pose)
    for _ in range(1500):
        plant.apply_handle_wrench(np.concatenate([push, np.zeros(3)]))
        plant.set_leg_forces(3000 * (target - plant.leg_lengths()) - 30 * plant.leg_velocities()
                             + 2.5)
        plant.step()
    R = rotation(plant.pose()[3:])
    w = plant.handle_wrench_true()
    h = desc.handle.com_height
    weight = np.array([0, 0, -desc.handle.mass * 9.81])
    f_sensor = R.T @ (push + weight)
    np.testing.assert_allclose(w[:3], f_sensor, atol=2e-3)
    np.testing.assert_allclose(w[3:], np.cross([0, 0, h], f_sensor), atol=1e-4)
    reading, overload = plant.read_wrench()
    np.testing.assert_allclose(reading[:3], f_sensor, atol=desc.sensor.force_resolution)
    assert not any(overload)


def test_ft_sensor_saturates_with_an_overload_flag(desc):
    plant = MujocoDevice(desc, ft_noise=False)
    reading, overload = plant.ft_sensor.measure(np.array([500.0, 0, 0, 0, 0, -30.0]))
    assert reading[0] == pytest.approx(400.0) and reading[5] == pytest.approx(-20.0)
    assert overload == (True, False, False, False, False, True)


def leg_pid(plant, geometry, pose_ref, integral, dt, kp=4000.0, kd=40.0, ki=40000.0):
    """A simple stabilizing PID on leg lengths (feedforward gravity alone is unstable)."""
    err = geometry.leg_lengths(pose_ref) - plant.read_leg_lengths()
    integral += err * dt
    return kp * err - kd * plant.leg_velocities() + ki * integral


def test_pid_holds_home_within_a_tenth_of_a_millimetre_for_5_s(plant, geometry):
    plant.reset()
    integral = np.zeros(6)
    worst = 0.0
    for k in range(5000):
        plant.set_leg_forces(leg_pid(plant, geometry, geometry.home, integral, plant.period))
        plant.step()
        if k > 500:
            worst = max(worst, np.max(np.abs(plant.pose()[:3] - geometry.home[:3])))
    assert worst < 1e-4
    assert plant.warnings == 0


def test_thesis_trajectory_20_s_without_warnings_and_with_tight_loop_closure(plant, geometry):
    plant.reset(thesis_trajectory(0.0))
    integral = np.zeros(6)
    worst_closure, worst_err = 0.0, 0.0
    for k in range(20000):
        t = k * plant.period
        ref = thesis_trajectory(t + plant.period)
        plant.set_leg_forces(leg_pid(plant, geometry, ref, integral, plant.period))
        plant.step()
        worst_closure = max(worst_closure, plant.loop_closure_error())
        if k > 1000:
            worst_err = max(worst_err, np.max(np.abs(plant.pose()[:3] - ref[:3])))
    assert plant.warnings == 0
    assert worst_closure < 1e-6
    assert worst_err < 2e-3  # the PID follows it (a sanity check of the plant, not a controller)
