import numpy as np

from app.devices.simulated import SimulatedDevice
from app.model.wrench import HandleWrench
from sim.rotation import rotation


def test_tare_removes_the_handle_weight(desc):
    hw = HandleWrench.from_description(desc)
    pose = desc.home_pose
    bias = np.array([0.3, -0.2, 1.0, 0.01, 0.02, -0.01])
    reading = hw.weight_sensor(np.eye(3)) + bias
    hw.tare(np.tile(reading, (10, 1)), pose)
    np.testing.assert_allclose(hw.bias, bias, atol=1e-12)
    np.testing.assert_allclose(hw.hand_wrench_base(reading, pose), 0, atol=1e-12)


def test_rotated_platform_still_gives_the_base_frame_hand_wrench(desc):
    hw = HandleWrench.from_description(desc)
    bias = np.array([0.1, 0.2, -0.3, 0.0, 0.001, 0.0])
    hw.tare(hw.weight_sensor(np.eye(3)) + bias, desc.home_pose)
    pose = np.array([0, 0, 0.26, 0.1, -0.15, 0.4])
    R = rotation(pose[3:])
    hand_base = np.array([2.0, -1.0, 0.5, 0.0, 0.0, 0.0])
    # What the sensor reads: weight + hand force (and its moment about the sensing point).
    f = R.T @ hand_base[:3]
    c = np.array([0, 0, desc.handle.com_height])
    reading = hw.weight_sensor(R) + np.concatenate([f, np.cross(c, f)]) + bias
    got = hw.hand_wrench_base(reading, pose)
    np.testing.assert_allclose(got[:3], hand_base[:3], atol=1e-12)
    np.testing.assert_allclose(got[3:], np.cross(R @ c, hand_base[:3]), atol=1e-12)


def test_simulated_sensor_tared_at_rest_reads_the_hand_push_in_the_base_frame(desc, geometry):
    """Against the MuJoCo plant: hold the platform tilted, tare, then push the handle."""
    dev = SimulatedDevice(desc, ft_noise=False)
    pose = geometry.home + np.array([0, 0, 0, 0.08, -0.05, 0.3])
    dev.reset(pose)
    target = geometry.leg_lengths(pose)

    def hold(n, push):
        out = []
        for _ in range(n):
            dev.apply_handle_wrench(push)
            dev.command_leg_forces(3000 * (target - dev.plant.leg_lengths())
                                   - 30 * dev.plant.leg_velocities() + 2.5)
            dev.step()
            out.append(dev.read_wrench().wrench_sensor)
        return np.array(out)
    hw = HandleWrench.from_description(desc)
    hw.tare(hold(800, np.zeros(6))[-200:], dev.true_pose())
    push = np.array([1.5, -2.0, 0.5, 0, 0, 0])
    readings = hold(800, push)[-200:]
    got = hw.hand_wrench_base(readings.mean(axis=0), dev.true_pose())
    np.testing.assert_allclose(got[:3], push[:3], atol=0.03)
