"""The one rotation module: R = Rz(yaw) Ry(pitch) Rx(roll), its inverses, Euler rates."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from sim.rotation import (
    euler_rate_matrix,
    euler_rate_matrix_dot,
    quat_from_rpy,
    rotation,
    rpy_from_quat,
    rpy_from_rotation,
)

RNG = np.random.default_rng(3)
ANGLES = [RNG.uniform([-math.pi, -1.4, -math.pi], [math.pi, 1.4, math.pi]) for _ in range(20)]


def _axis(axis: int, angle: float) -> np.ndarray:
    """The right-handed rotation by `angle` about x, y or z (0, 1, 2)."""
    c, s = math.cos(angle), math.sin(angle)
    return [np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])][axis]


@pytest.mark.parametrize("rpy", ANGLES)
def test_rotation_is_yaw_pitch_roll_about_fixed_axes(rpy):
    R = rotation(rpy)
    expected = _axis(2, rpy[2]) @ _axis(1, rpy[1]) @ _axis(0, rpy[0])
    np.testing.assert_allclose(R, expected, atol=1e-15)
    np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(rpy_from_rotation(R), rpy, atol=1e-12)


@pytest.mark.parametrize("rpy", ANGLES)
def test_quaternion_is_mujocos_and_inverts(rpy):
    q = quat_from_rpy(rpy)
    theirs = np.empty(4)
    mujoco.mju_euler2Quat(theirs, np.asarray(rpy, float), "XYZ")  # extrinsic x, y, z
    np.testing.assert_allclose(q, theirs, atol=1e-15)
    R = np.empty(9)
    mujoco.mju_quat2Mat(R, q)
    np.testing.assert_allclose(R.reshape(3, 3), rotation(rpy), atol=1e-15)
    np.testing.assert_allclose(rpy_from_quat(q), rpy, atol=1e-12)


@pytest.mark.parametrize("rpy", ANGLES[:5])
def test_euler_rates_give_the_world_angular_velocity(rpy):
    rate = np.array([0.3, -0.7, 1.1])
    h = 1e-6
    Rdot = (rotation(rpy + h * rate) - rotation(rpy - h * rate)) / (2 * h)
    W = Rdot @ rotation(rpy).T                      # skew(omega), world frame
    omega = np.array([W[2, 1], W[0, 2], W[1, 0]])
    np.testing.assert_allclose(euler_rate_matrix(rpy) @ rate, omega, atol=1e-8)
    Edot = (euler_rate_matrix(rpy + h * rate) - euler_rate_matrix(rpy - h * rate)) / (2 * h)
    np.testing.assert_allclose(euler_rate_matrix_dot(rpy, rate), Edot, atol=1e-8)
