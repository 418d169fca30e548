"""The MuJoCo-simulated Stewart device: physics, leg encoders and the F/T sensor.

Wraps the MJCF of `sim.mjcf` with what a user of the device needs: set leg
forces, step 1 ms, read leg lengths and the sensor wrench, push the handle with
a simulated hand, and reset to any reachable pose with consistent joint states.

F/T sign and frame: the reading is the wrench the handle applies to the
sensor, in the sensor frame (it turns with the platform), about the sensing
point: a hand pushing the handle along +x reads +fx, and at rest the handle's
weight reads fz = -m_handle g. (MuJoCo's `force` sensor reports the opposite,
platform-on-handle, wrench; we flip it.)
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np

from sim.mjcf import build_mjcf, home_leg_directions
from sim.rotation import euler_rate_matrix, quat_from_rpy, rotation, rpy_from_quat
from sim.sensors import ForceTorqueSensor, LegEncoder


class SimulationError(RuntimeError):
    """MuJoCo reported a warning (instability, bad state): the run cannot be trusted."""


class MujocoDevice:
    """Simulated Stewart device.

    desc: device description (`app.devices.description.DeviceDescription` or alike).
    seed: seeds sensor noise. leg_noise_counts: encoder noise std [counts].
    ft_noise: add the sensor's noise; ft_bias: (6,) constant sensor bias.
    """

    def __init__(self, desc: Any, seed: int = 0, leg_noise_counts: float = 0.0,
                 ft_noise: bool = True, ft_bias=None, timestep: float = 0.001) -> None:
        self.desc = desc
        self.xml = build_mjcf(desc, timestep)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        self.period = self.model.opt.timestep
        m = self.model
        self._plat_body = m.body("platform").id
        self._handle_body = m.body("handle").id
        jnt = [m.joint(f"slide{i}") for i in range(6)]
        self._slide_q = np.array([j.qposadr[0] for j in jnt])
        self._slide_v = np.array([j.dofadr[0] for j in jnt])
        self._hinge_q = np.array([[m.joint(f"u{i}x").qposadr[0], m.joint(f"u{i}y").qposadr[0]]
                                  for i in range(6)])
        self._tip_sites = [m.site(f"tip{i}").id for i in range(6)]
        self._pj_sites = [m.site(f"pj{i}").id for i in range(6)]
        self._ft = (m.sensor("ft_force").adr[0], m.sensor("ft_torque").adr[0])
        if self._ft[1] != self._ft[0] + 3:
            raise SimulationError("the MJCF's ft_torque sensor must follow ft_force")
        self._ft_data = self.data.sensordata[self._ft[0]:self._ft[0] + 6]  # a live view
        self._max_force = float(desc.actuator.max_force)
        _, self.home_lengths = home_leg_directions(desc)
        self._leg_rot = [self._body_rot(f"housing{i}") for i in range(6)]
        self.seed = seed
        self._noise = (leg_noise_counts, ft_noise, ft_bias)
        self.reset()

    def _body_rot(self, name: str) -> np.ndarray:
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, self.model.body(name).quat)
        return R.reshape(3, 3)

    # -- state ------------------------------------------------------------------
    def reset(self, pose=None, seed: int | None = None) -> None:
        """Rest at `pose` (default home) with every joint on the closed-loop manifold."""
        pose = np.asarray(self.desc.home_pose if pose is None else pose, float)
        if seed is not None:
            self.seed = seed
        d = self.data
        mujoco.mj_resetData(self.model, d)
        d.qpos[0:3] = pose[:3]
        d.qpos[3:7] = quat_from_rpy(pose[3:])
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, d.qpos[3:7])
        tips = pose[:3] + self.desc.platform_joints @ R.reshape(3, 3).T
        for i in range(6):
            leg = tips[i] - self.desc.base_joints[i]
            length = np.linalg.norm(leg)
            u = self._leg_rot[i].T @ (leg / length)
            d.qpos[self._hinge_q[i, 0]] = math.atan2(-u[1], u[2])
            d.qpos[self._hinge_q[i, 1]] = math.asin(u[0])
            d.qpos[self._slide_q[i]] = length - self.home_lengths[i]
        mujoco.mj_forward(self.model, d)
        rng = np.random.default_rng(self.seed)
        leg_noise, ft_noise, ft_bias = self._noise
        act, sen = self.desc.actuator, self.desc.sensor
        self.encoder = LegEncoder(act.min_length, act.stroke, act.position_counts, leg_noise,
                                  np.random.default_rng(rng.integers(2**63)))
        noise = [sen.force_noise] * 3 + [sen.torque_noise] * 3 if ft_noise else [0.0] * 6
        self.ft_sensor = ForceTorqueSensor(
            sen.force_resolution, sen.torque_resolution,
            np.concatenate([sen.force_capacity, sen.torque_capacity]), np.array(noise),
            ft_bias, np.random.default_rng(rng.integers(2**63)))
        self._warnings = 0
        self._warning_counts = d.warning.number

    @property
    def time(self) -> float:
        return float(self.data.time)

    def pose(self) -> np.ndarray:
        """True platform pose [px, py, pz, roll, pitch, yaw]."""
        q = self.data.qpos
        return np.concatenate([q[0:3], rpy_from_quat(q[3:7])])

    def velocity(self) -> np.ndarray:
        """True platform velocity [pdot; Euler rates]."""
        q, v = self.data.qpos, self.data.qvel
        R = np.empty(9)
        mujoco.mju_quat2Mat(R, q[3:7])
        omega_world = R.reshape(3, 3) @ v[3:6]  # free-joint angular velocity is body-frame
        E = euler_rate_matrix(rpy_from_quat(q[3:7]))
        return np.concatenate([v[0:3], np.linalg.solve(E, omega_world)])

    def leg_lengths(self) -> np.ndarray:
        """True pin-to-pin leg lengths (6,) [m]."""
        return self.data.qpos[self._slide_q] + self.home_lengths

    def leg_velocities(self) -> np.ndarray:
        return self.data.qvel[self._slide_v].copy()

    def loop_closure_error(self) -> float:
        """Largest distance between a rod tip and its platform joint [m]."""
        x = self.data.site_xpos
        return float(np.max(np.linalg.norm(x[self._tip_sites] - x[self._pj_sites], axis=1)))

    def handle_wrench_true(self) -> np.ndarray:
        """Handle-on-sensor wrench in the sensor frame, before the sensor model [N, N m]."""
        s = self.data.sensordata
        return -np.concatenate([s[self._ft[0]:self._ft[0] + 3], s[self._ft[1]:self._ft[1] + 3]])

    def effective_dynamics(self, pose=None) -> tuple[np.ndarray, np.ndarray]:
        """The whole mechanism's mass matrix M (6, 6) and gravity force G (6,) in the
        platform's Euler coordinates at `pose` (default home), legs included.

        Measured through MuJoCo: the accelerations that unit generalized forces on the
        platform cause from rest give M^-1 column by column; the free fall gives G.
        The device is reset to `pose` afterwards.
        """
        pose = np.asarray(self.desc.home_pose if pose is None else pose, float)
        m, d = self.model, self.data
        gravity = m.opt.gravity.copy()
        R, E = rotation(pose[3:]), euler_rate_matrix(pose[3:])

        def euler_accel(wrench) -> np.ndarray:
            self.reset(pose)
            d.xfrc_applied[self._plat_body] = wrench
            mujoco.mj_forward(m, d)
            return np.concatenate([d.qacc[0:3], np.linalg.solve(E, R @ d.qacc[3:6])])
        try:
            m.opt.gravity[:] = 0.0
            Minv = np.empty((6, 6))
            for i in range(6):
                F = np.zeros(6)
                F[i] = 0.1 if i < 3 else 1e-3
                wrench = np.concatenate([F[:3], np.linalg.solve(E.T, F[3:])])
                Minv[:, i] = euler_accel(wrench) / F[i]
            M = np.linalg.inv(Minv)
            M = (M + M.T) / 2
            m.opt.gravity[:] = gravity
            G = -M @ euler_accel(np.zeros(6))
        finally:
            m.opt.gravity[:] = gravity
            d.xfrc_applied[:] = 0.0
            self.reset(pose)
        return M, G

    # -- device API ---------------------------------------------------------------
    def read_leg_lengths(self) -> np.ndarray:
        out = np.empty(6)
        self.encoder.measure_joints(self.data.qpos, self._slide_q, self.home_lengths, out)
        return out

    def read_wrench(self) -> tuple[np.ndarray, tuple[bool, ...]]:
        # MuJoCo's force/torque sensors sit next to each other: one slice, sign flipped.
        return self.ft_sensor.measure(self._ft_data, -1.0)

    def set_leg_forces(self, tau) -> None:
        """Leg forces [N] (+ extends); MuJoCo clips them to the actuator's max force (ctrlrange)."""
        self.data.ctrl[:] = tau

    def apply_handle_wrench(self, wrench_world) -> None:
        """External wrench on the handle at its COM, base frame (the operator's hand)."""
        self.data.xfrc_applied[self._handle_body] = wrench_world

    def apply_platform_wrench(self, wrench_world) -> None:
        """External wrench on the platform at its centre, base frame (a disturbance)."""
        self.data.xfrc_applied[self._plat_body] = wrench_world

    def step(self, n: int = 1) -> None:
        mujoco.mj_step(self.model, self.data, nstep=n)
        if self._warning_counts.any():  # a live view of data.warning[:].number
            self._warnings += int(self._warning_counts.sum())
            names = [mujoco.mjtWarning(i).name for i, w in enumerate(self.data.warning)
                     if w.number]
            self._warning_counts[:] = 0
            raise SimulationError(f"MuJoCo warning at t = {self.time:.3f} s: {', '.join(names)}")

    @property
    def warnings(self) -> int:
        return self._warnings
