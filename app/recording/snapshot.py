"""What a user watches: one picklable snapshot of the whole session.

The engine fills it (`SessionEngine.snapshot()`); the UI process reads it at
about 30 Hz and the recorder writes it to the time series. Frames and units:
base frame for the device [m, rad, N, N m], world frame for the robot [m, rad],
handle frame = robot frame for the feedback force (fx forward, fy left) [N].
Legs are in index order 0..5 (thesis legs 1..6).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.haptics.safety import SafetyState


@dataclass(frozen=True)
class Snapshot:
    t: float                           # mission time [s]: time spent running
    loop_t: float                      # the haptic loop's time [s] at this tick (every state)
    state: str                         # ready | running | paused | stopped | done
    status: str                        # one line for the status bar
    # device
    controller: str                    # display name
    gains_preset: str
    pose: np.ndarray                   # measured platform pose (6,)
    reference: np.ndarray              # admittance reference X_d (6,)
    tracking_error: np.ndarray         # X_d - X (6,)
    handle_xy: np.ndarray              # handle offset from home (x forward, y left) (2,) [m]
    wrench_hand: np.ndarray            # the hand's wrench, base frame (6,)
    wrench_sensor: np.ndarray          # raw F/T reading, sensor frame (6,)
    feedback_force: np.ndarray         # rendered feedback, handle frame (2,) [N]
    tau_command: np.ndarray            # leg forces commanded (6,) [N]
    tau_applied: np.ndarray            # leg forces the (faulty) actuators deliver (6,) [N]
    leg_limit: float                   # leg-force limit [N], for colouring
    rho: np.ndarray                    # lost effectiveness per leg (6,)
    bias: np.ndarray                   # bias per leg (6,) [N]
    faulty: tuple[bool, ...]           # per leg
    faults_name: str
    safety_state: SafetyState          # running | holding | off
    safety_reason: str | None
    feedback_enabled: bool
    hand_target: np.ndarray | None     # the live/scripted hand's target offset (6,), None = off
    # world
    world_name: str
    robot_pose: tuple[float, float, float]
    robot_velocity: tuple[float, float]   # (v, omega) as it moves
    robot_command: tuple[float, float]    # (v, omega) the mapping asks for
    scan_ranges: np.ndarray | None        # latest lidar ranges (360,) [m], inf = no return
    scan_pose: tuple[float, float, float] | None
    scan_angle_min: float
    scan_angle_increment: float
    path: np.ndarray                      # (n, 2) robot positions so far, 5 cm apart
    collisions: int
    clearance: float
    mission: dict = field(default_factory=dict)
    # chattering_n_per_s, rms_tau_n, max_tau_n, reaching_time_s, eso_peak so far
    # (`app.control.metrics`; reaching_time_s is inf until every timed axis settled)
    control_metrics: dict = field(default_factory=dict)
    # loop timing (filled by the process that paces the engine)
    loop_rate_hz: float = 0.0
    tick_p50_ms: float = 0.0
    tick_p99_ms: float = 0.0
    events: tuple[str, ...] = ()          # recent safety/user events, newest last
