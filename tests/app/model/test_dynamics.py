import numpy as np

from app.model.dynamics import NominalDynamics


def rk4_free_motion(dyn, x, v, dt, n):
    """Integrate M xdd + V = 0 (no gravity, no force)."""
    def acc(x, v):
        M, V, _ = dyn.terms(x, v)
        return np.linalg.solve(M, -V)
    for _ in range(n):
        k1x, k1v = v, acc(x, v)
        k2x, k2v = v + dt / 2 * k1v, acc(x + dt / 2 * k1x, v + dt / 2 * k1v)
        k3x, k3v = v + dt / 2 * k2v, acc(x + dt / 2 * k2x, v + dt / 2 * k2v)
        k4x, k4v = v + dt * k3v, acc(x + dt * k3x, v + dt * k3v)
        x = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return x, v


def kinetic_energy(dyn, x, v):
    return 0.5 * v @ dyn.terms(x, v)[0] @ v


def test_free_rigid_body_conserves_kinetic_energy():
    for com in [(0.0, 0.0, 0.0), (0.0, 0.01, 0.03)]:
        dyn = NominalDynamics(0.145, (2.96223e-4, 3.5e-4, 5.88962e-4), com, gravity=0.0)
        x0 = np.array([0.0, 0.0, 0.26, 0.1, -0.2, 0.3])
        v0 = np.array([0.01, -0.02, 0.0, 2.0, -1.5, 3.0])
        x1, v1 = rk4_free_motion(dyn, x0, v0, 1e-4, 2000)
        assert abs(kinetic_energy(dyn, x1, v1) / kinetic_energy(dyn, x0, v0) - 1) < 1e-8


def test_mass_matrix_derivative_minus_twice_coriolis_is_skew():
    """dM/dt - 2C is skew for the Christoffel C; checked as v.(dM/dt v) = 2 v.V(x, v)."""
    dyn = NominalDynamics(0.145, (2.96223e-4, 2.96223e-4, 5.88962e-4))
    rng = np.random.default_rng(0)
    for _ in range(20):
        x = np.concatenate([[0, 0, 0.26], rng.uniform(-0.4, 0.4, 3)])
        v = rng.uniform(-2, 2, 6)
        h = 1e-6
        Md = (dyn.terms(x + h * v, v)[0] - dyn.terms(x - h * v, v)[0]) / (2 * h)
        assert abs(v @ Md @ v - 2 * v @ dyn.terms(x, v)[1]) < 1e-9


def test_gravity_and_translational_mass(desc):
    dyn = NominalDynamics.from_description(desc)
    M, V, G = dyn.terms(desc.home_pose, np.zeros(6))
    np.testing.assert_allclose(np.diag(M)[:3], 0.145)
    np.testing.assert_allclose(np.diag(M)[3:], [2.96223e-4, 2.96223e-4, 5.88962e-4])
    np.testing.assert_allclose(G, [0, 0, 0.145 * 9.81, 0, 0, 0])
    np.testing.assert_allclose(V, 0)


def test_handle_and_sensor_as_com_offset_add_their_weight(desc):
    dyn = NominalDynamics.from_description(desc, include_handle=True)
    _, _, G = dyn.terms(desc.home_pose, np.zeros(6))
    total = desc.platform_mass + desc.sensor.mass + desc.handle.mass
    assert G[2] == np.float64(total * 9.81)
    # Tilting puts the COM off the axis: gravity then has a moment about the centre.
    _, _, G_tilt = dyn.terms(np.array([0, 0, 0.26, 0.1, 0, 0]), np.zeros(6))
    assert G_tilt[3] < 0 < dyn.com_offset[2]
