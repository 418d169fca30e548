"""Model estimation: a safe excitation run, then linear least squares on the regressor form.

Excitation: a sum of sines per pose axis about home (periods that do not share
a common short cycle), scaled so every leg stays inside its stroke with a
margin and the platform stays well below the safety speed limits; Proposed FTC
with the `simulation` gains and the `identified` model tracks it, and the run
is stopped like any run (`app.research.runs` watchdog). Recorded: leg lengths
(the encoders) and the leg forces applied.

Fit. The moving body (platform, sensor, handle) is one rigid body with mass m,
first moment h = m c (c the COM in the platform frame) and inertia I_P about
the platform centre P; each leg adds a lumped mass m_leg moving along its axis.
The Newton-Euler equations, in the platform frame about P, are linear in
theta = [m, h (3), I_P (6), m_leg]:

    f_b = m a_b + (alpha x + omega x omega x) h
    n_b = -a_b x h + L(alpha) I_P + omega x L(omega) I_P
    + m_leg sum_i (l_i'' + g u_iz) [u_i; r_i x u_i]   (the legs' share of the wrench)

with a_b = R^T (p'' - g), omega, alpha the platform's angular velocity and
acceleration (body frame), u_i the leg directions, r_i the platform joints;
the left side is the actuators' wrench sum_i tau_i [u_i; r_i x u_i]. Poses and
forces are smoothed by the same zero-phase filter before differentiating
(encoder quantization), rows are scaled to unit RMS per component, and the
standard errors come from the residual variance and (A^T A)^-1 over decimated
samples.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from app.model.dynamics import GRAVITY
from app.model.model_file import EstimatedModel, inertia_matrix

if TYPE_CHECKING:
    from app.devices.description import DeviceDescription
    from app.devices.haptic_device import HapticDevice
    from app.model.kinematics import StewartGeometry

# Excitation: frequencies [Hz] per axis (x, y, z, roll, pitch, yaw) and peak offsets.
FREQS_HZ = ((0.31, 1.13, 2.07), (0.43, 1.37, 2.29), (0.53, 1.61, 1.97),
            (0.37, 1.21, 2.17), (0.47, 1.49, 2.41), (0.59, 1.73, 2.53))
PEAK = (0.010, 0.010, 0.010, math.radians(3), math.radians(3), math.radians(3))
STROKE_MARGIN = 0.1     # of the stroke, kept free at both ends
SPEED_FRACTION = 0.25   # of the safety speed limits
RAMP_S = 1.0            # smooth start of the excitation [s]
SETTLE_S = 1.5          # samples before this are not fitted [s]
SMOOTH_S = 0.02         # half-width of the triangular smoothing kernel [s]
DECIMATE = 10           # fit every 10th sample
PARAMS = ("m", "hx", "hy", "hz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz", "m_leg")


class Excitation:
    """Sum-of-sines reference about home: X_d, dX_d/dt, d2X_d/dt2 at t, ramped in smoothly."""

    def __init__(self, home: np.ndarray, scale: float = 1.0) -> None:
        self.home = np.asarray(home, float)
        self.scale = scale
        rng = np.random.default_rng(7)
        self.phase = rng.uniform(0, 2 * math.pi, (6, 3))
        self.w = 2 * math.pi * np.array(FREQS_HZ)
        self.amp = np.array(PEAK)[:, None] / 3 * np.ones((6, 3))

    def __call__(self, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        arg = self.w * t + self.phase
        a = self.amp * self.scale
        x = (a * np.sin(arg)).sum(1)
        v = (a * self.w * np.cos(arg)).sum(1)
        acc = -(a * self.w**2 * np.sin(arg)).sum(1)
        # ramp r(t) = smoothstep over RAMP_S multiplies the offset
        if t < RAMP_S:
            s = t / RAMP_S
            r, dr, ddr = s * s * (3 - 2 * s), 6 * s * (1 - s) / RAMP_S, (6 - 12 * s) / RAMP_S**2
            x, v, acc = r * x, r * v + dr * x, r * acc + 2 * dr * v + ddr * x
        return self.home + x, v, acc

    def peak_speed(self) -> np.ndarray:
        return (self.amp * self.scale * self.w).sum(1)


def safe_excitation(geometry: StewartGeometry, desc: DeviceDescription,
                    duration: float) -> Excitation:
    """The excitation, scaled down until it keeps the stroke margin and the speed budget."""
    from app.haptics.safety import SafetyConfig

    act = desc.actuator
    lo = act.min_length + STROKE_MARGIN * act.stroke
    hi = act.max_length - STROKE_MARGIN * act.stroke
    safety = SafetyConfig()
    ex = Excitation(geometry.home)
    for _ in range(20):
        speed = ex.peak_speed()
        fast = max(speed[:3].max() / safety.max_linear_speed,
                   speed[3:].max() / safety.max_angular_speed) / SPEED_FRACTION
        lengths = np.array([geometry.leg_lengths(ex(t)[0])
                            for t in np.arange(0.0, duration, 0.01)])
        if fast <= 1.0 and lengths.min() >= lo and lengths.max() <= hi:
            return ex
        ex = Excitation(geometry.home, ex.scale * 0.8)
    raise ValueError("no safe excitation found for this device's stroke")


@dataclass(frozen=True)
class Recording:
    t: np.ndarray          # (n,) [s]
    lengths: np.ndarray    # (n, 6) measured leg lengths [m]
    tau: np.ndarray        # (n, 6) applied leg forces [N]
    outcome: str


def smooth(x: np.ndarray, dt: float) -> np.ndarray:
    """Zero-phase triangular smoothing along axis 0 (half-width SMOOTH_S), edges reflected."""
    half = max(1, int(round(SMOOTH_S / dt)))
    k = np.convolve(np.ones(half), np.ones(half))
    k /= k.sum()
    pad = len(k) // 2
    xp = np.concatenate([x[pad:0:-1], x, x[-2:-pad - 2:-1]])
    return np.stack([np.convolve(xp[:, j], k, mode="valid") for j in range(x.shape[1])], 1)


def _skew(v: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def _L(v: np.ndarray) -> np.ndarray:
    """I v = L(v) [ixx, iyy, izz, ixy, ixz, iyz]."""
    return np.array([[v[0], 0, 0, v[1], v[2], 0], [0, v[1], 0, v[0], 0, v[2]],
                     [0, 0, v[2], 0, v[0], v[1]]])


def regression(geometry: StewartGeometry, rec: Recording) -> tuple[np.ndarray, np.ndarray]:
    """(A (6N, 11), y (6N,)): the regressor rows and the actuators' wrench (body frame)."""
    from sim.rotation import euler_rate_matrix, euler_rate_matrix_dot, rotation

    dt = float(rec.t[1] - rec.t[0])
    guess = geometry.home
    poses = np.empty((len(rec.t), 6))
    for k, lengths in enumerate(rec.lengths):
        guess = geometry.forward(lengths, guess=guess, tol=1e-12)
        poses[k] = guess
    poses = smooth(poses, dt)
    tau = smooth(rec.tau, dt)
    vel = np.gradient(poses, dt, axis=0)
    acc = np.gradient(vel, dt, axis=0)
    lengths = np.array([geometry.leg_lengths(p) for p in poses])
    l_dd = np.gradient(np.gradient(lengths, dt, axis=0), dt, axis=0)
    g_vec = np.array([0.0, 0.0, -GRAVITY])
    rows, ys = [], []
    edge = int(round(SETTLE_S / dt))
    for k in range(edge, len(rec.t) - edge // 3, DECIMATE):
        p, v, a = poses[k], vel[k], acc[k]
        R = rotation(p[3:6])
        E, Ed = euler_rate_matrix(p[3:6]), euler_rate_matrix_dot(p[3:6], v[3:6])
        w = R.T @ (E @ v[3:6])
        al = R.T @ (E @ a[3:6] + Ed @ v[3:6])
        ab = R.T @ (a[:3] - g_vec)
        r = geometry.platform_joints @ R.T           # (6, 3) world, from P
        tips = p[:3] + r
        d = tips - geometry.base_joints
        u = d / np.linalg.norm(d, axis=1, keepdims=True)
        lever = np.cross(r, u)
        W = np.concatenate([u.T @ tau[k], lever.T @ tau[k]])
        leg = (l_dd[k] + GRAVITY * u[:, 2])
        W_leg = np.concatenate([u.T @ leg, lever.T @ leg])
        Rb = np.zeros((6, 6))
        Rb[:3, :3] = Rb[3:, 3:] = R.T
        A = np.zeros((6, 11))
        A[:3, 0] = ab
        A[:3, 1:4] = _skew(al) + _skew(w) @ _skew(w)
        A[3:, 1:4] = -_skew(ab)
        A[3:, 4:10] = _L(al) + _skew(w) @ _L(w)
        A[:, 10] = Rb @ W_leg
        rows.append(A)
        ys.append(Rb @ W)
    return np.vstack(rows), np.concatenate(ys)


def fit(geometry: StewartGeometry, rec: Recording) -> EstimatedModel:
    """Least-squares estimate with standard errors (see the module docstring)."""
    A, y = regression(geometry, rec)
    n = len(y) // 6
    scale = 1.0 / np.sqrt((y.reshape(n, 6) ** 2).mean(0) + 1e-12)
    s = np.tile(scale, n)
    As, ys = A * s[:, None], y * s
    theta, *_ = np.linalg.lstsq(As, ys, rcond=None)
    res = ys - As @ theta
    dof = max(1, len(ys) - len(theta))
    sigma2 = float(res @ res) / dof
    cov = sigma2 * np.linalg.pinv(As.T @ As)
    std = np.sqrt(np.maximum(np.diag(cov), 0.0))
    raw_res = y - A @ theta
    m = float(theta[0])
    com = theta[1:4] / m
    com_std = std[1:4] / abs(m)
    c = com
    I_P = inertia_matrix(theta[4:10])
    I_c = I_P - m * (float(c @ c) * np.eye(3) - np.outer(c, c))
    inertia = (I_c[0, 0], I_c[1, 1], I_c[2, 2], I_c[0, 1], I_c[0, 2], I_c[1, 2])
    return EstimatedModel(
        mass=m, com=(float(com[0]), float(com[1]), float(com[2])),
        inertia=tuple(float(v) for v in inertia),
        leg_mass=float(theta[10]), mass_std=float(std[0]),
        com_std=tuple(float(v) for v in com_std),
        inertia_std=tuple(float(v) for v in std[4:10]), leg_mass_std=float(std[10]),
        residual_rms_n=float(np.sqrt(np.mean(raw_res ** 2))), samples=n)


def record(device: HapticDevice, desc: DeviceDescription, duration: float,
           pose_fn: Callable[[], np.ndarray] | None = None) -> Recording:
    """Run the excitation on `device`; the leg lengths and the applied forces.

    pose_fn() -> pose (6,) for the watchdog: by default FK of the measured legs."""
    from app.control.controllers import make_controller
    from app.control.gains import GAIN_PRESETS
    from app.haptics.tracking import run_tracking
    from app.model.dynamics import nominal_model
    from app.research.runs import SafeStop, stroke_of, watchdog

    geometry = desc.geometry()
    ex = safe_excitation(geometry, desc, duration)
    controller = make_controller("proposed", GAIN_PRESETS["simulation"],
                                 nominal_model(desc, "identified"), device.period,
                                 leg_force_limit=desc.actuator.max_force)
    if pose_fn is None:
        def pose_fn() -> np.ndarray:
            return geometry.forward(device.read_leg_lengths())
    check = watchdog(pose_fn, geometry, stroke_of(desc), reference=ex)
    outcome = "ok"
    try:
        result = run_tracking(device, controller, geometry, duration, reference=ex,
                              progress=check, progress_every=0.01)
    except SafeStop as stop:
        raise IdentifyError(f"the excitation run was stopped: {stop}") from None
    lengths = np.array([geometry.leg_lengths(p) for p in result.x_measured])
    return Recording(result.t, lengths, result.tau_applied, outcome)


class IdentifyError(RuntimeError):
    """The excitation could not run to the end (the device was stopped)."""
