import mujoco
import numpy as np
import pytest

from app.devices.description import DeviceDescription
from app.model.kinematics import KinematicsError, WorkspaceError
from sim.mujoco_device import MujocoDevice
from sim.rotation import euler_rate_matrix, rotation, rpy_from_rotation

SPAN = np.array([0.02, 0.02, 0.02, 0.12, 0.12, 0.15])  # reachable random-pose box around home


def random_poses(geometry, n, seed=0):
    rng = np.random.default_rng(seed)
    poses = []
    while len(poses) < n:
        x = geometry.home + rng.uniform(-1, 1, 6) * SPAN
        if geometry.workspace_violation(x) is None:
            poses.append(x)
    return poses


def test_default_geometry_matches_the_thesis_device(geometry):
    np.testing.assert_allclose(geometry.leg_lengths(geometry.home), 0.269785, atol=1e-6)
    a, b = geometry.base_joints, geometry.platform_joints
    assert np.linalg.norm(a[0] - a[1]) == pytest.approx(0.054, abs=1e-6)
    assert np.linalg.norm(a[1] - a[2]) == pytest.approx(0.198, abs=1e-6)
    assert np.linalg.norm(b[0] - b[1]) == pytest.approx(0.126, abs=1e-6)
    assert np.linalg.norm(b[1] - b[2]) == pytest.approx(0.054, abs=1e-6)


def test_rotation_order_and_inverse():
    rpy = np.array([0.1, -0.2, 0.3])
    def axis(k, a):
        R = np.eye(3)
        i, j = [(1, 2), (0, 2), (0, 1)][k]
        c, s = np.cos(a), np.sin(a)
        R[i, i], R[i, j], R[j, i], R[j, j] = c, -s, s, c
        if k == 1:
            R[i, j], R[j, i] = s, -s
        return R
    np.testing.assert_allclose(rotation(rpy), axis(2, 0.3) @ axis(1, -0.2) @ axis(0, 0.1),
                               atol=1e-15)
    np.testing.assert_allclose(rpy_from_rotation(rotation(rpy)), rpy, atol=1e-15)


def test_ik_fk_round_trip_over_1000_random_poses(geometry):
    worst = 0.0
    for x in random_poses(geometry, 1000):
        worst = max(worst, np.max(np.abs(geometry.forward(geometry.leg_lengths(x)) - x)))
    assert worst < 1e-9


def test_fk_warm_start_converges_from_the_previous_tick(geometry):
    x = random_poses(geometry, 1, seed=3)[0]
    guess = x + 2e-5
    np.testing.assert_allclose(geometry.forward(geometry.leg_lengths(x), guess), x, atol=1e-12)


def test_fk_reports_impossible_lengths(geometry):
    with pytest.raises(KinematicsError, match="did not converge"):
        geometry.forward(np.array([0.1, 0.5, 0.1, 0.5, 0.1, 0.5]))


def test_jacobian_matches_finite_differences(geometry):
    h = 1e-7
    for x in random_poses(geometry, 50, seed=1):
        J = geometry.jacobian(x)
        J_fd = np.column_stack([(geometry.leg_lengths(x + h * e) - geometry.leg_lengths(x - h * e))
                                / (2 * h) for e in np.eye(6)])
        np.testing.assert_allclose(J, J_fd, atol=1e-8)


def test_euler_jacobian_is_twist_jacobian_times_euler_rate_map(geometry):
    x = random_poses(geometry, 1, seed=2)[0]
    E = euler_rate_matrix(x[3:])
    np.testing.assert_allclose(geometry.jacobian(x)[:, 3:], geometry.twist_jacobian(x)[:, 3:] @ E,
                               atol=1e-14)


def test_generalized_force_equals_the_wrench_mujoco_transmits(desc, geometry):
    """F = J.T tau: with g = 0 and the platform held by -[f; m], nothing accelerates, and the
    connect constraints push the platform with exactly [f; m] = J_t.T tau."""
    dev = MujocoDevice(desc, ft_noise=False)
    dev.model.opt.gravity[:] = 0
    rng = np.random.default_rng(4)
    for x in random_poses(geometry, 5, seed=5):
        dev.reset(x)
        tau = rng.uniform(-5, 5, 6)
        W = geometry.twist_jacobian(x).T @ tau  # [f; m] about the platform centre, base frame
        F = geometry.jacobian(x).T @ tau
        E = euler_rate_matrix(x[3:])
        np.testing.assert_allclose(F, np.concatenate([W[:3], E.T @ W[3:]]), atol=1e-12)
        dev.set_leg_forces(tau)
        dev.apply_platform_wrench(-W)
        mujoco.mj_forward(dev.model, dev.data)
        held = np.max(np.abs(dev.data.qacc))
        R = rotation(x[3:])
        np.testing.assert_allclose(dev.data.qfrc_constraint[0:3], W[:3], rtol=1e-3, atol=1e-4)
        np.testing.assert_allclose(R @ dev.data.qfrc_constraint[3:6], W[3:], rtol=1e-3, atol=1e-5)
        dev.apply_platform_wrench(np.zeros(6))
        mujoco.mj_forward(dev.model, dev.data)
        assert held < 1e-3 * np.max(np.abs(dev.data.qacc))  # unheld, the platform flies off


def test_workspace_check_names_the_leg_and_the_limit(geometry):
    assert geometry.workspace_violation(geometry.home) is None
    with pytest.raises(WorkspaceError, match=r"leg \d would be .* mm, above its maximum 315\.035"):
        geometry.check_workspace(geometry.home + np.array([0, 0, 0.06, 0, 0, 0]))
    with pytest.raises(WorkspaceError, match=r"below its minimum 224\.535 mm"):
        geometry.check_workspace(geometry.home - np.array([0, 0, 0.06, 0, 0, 0]))


def test_from_file_equals_default(desc, geometry, tmp_path):
    from importlib import resources

    path = resources.files("app") / "data" / "thesis_device.toml"
    g = DeviceDescription.from_file(str(path)).geometry()
    np.testing.assert_array_equal(g.base_joints, geometry.base_joints)
    default = DeviceDescription.default().geometry()
    np.testing.assert_array_equal(default.platform_joints, g.platform_joints)
