"""WorldSim: rates, determinism, the seam the session engine uses."""

from __future__ import annotations

import math

import pytest

from sim.world_file import load_world
from sim.world_sim import WorldSim


def drive(sim: WorldSim, seconds: float, dt: float, v=0.2, w=0.4):
    sim.set_command(v, w)
    for _ in range(round(seconds / dt)):
        sim.step(dt)


def test_scans_at_5_hz_of_sim_time_from_t0():
    sim = WorldSim(load_world("thesis-course"), seed=1)
    assert sim.latest_scan.stamp == 0.0 and sim.scan_pose == sim.robot_pose
    stamps = []
    sim.set_command(0.2, 0.0)
    for _ in range(100):                 # 1 s at 100 Hz
        sim.step(0.01)
        if sim.latest_scan.stamp not in stamps:
            stamps.append(sim.latest_scan.stamp)
    assert stamps == pytest.approx([0.0, 0.2, 0.4, 0.6, 0.8, 1.0])
    assert sim.time == pytest.approx(1.0)
    # The scan pose is where the robot was at the scan, not where it is now.
    sim.step(0.05)
    assert sim.scan_pose != sim.robot_pose


def test_same_seed_same_run_and_reset_restarts_it():
    a = WorldSim(load_world("thesis-course"), seed=3)
    b = WorldSim(load_world("thesis-course"), seed=3)
    drive(a, 5.0, 0.01)
    drive(b, 5.0, 0.01)
    assert a.robot_pose == b.robot_pose
    assert (a.latest_scan.ranges == b.latest_scan.ranges).all()
    pose, ranges = a.robot_pose, a.latest_scan.ranges.copy()
    a.reset()
    assert a.robot_pose == pytest.approx(a.spec.start_pose) and a.time == 0.0
    drive(a, 5.0, 0.01)
    assert a.robot_pose == pose and (a.latest_scan.ranges == ranges).all()


def test_long_steps_are_split_into_physics_substeps():
    a = WorldSim(load_world("open"), seed=0)
    b = WorldSim(load_world("open"), seed=0)
    drive(a, 2.0, 0.01)
    drive(b, 2.0, 0.05)            # five 10 ms sub-steps each
    assert math.dist(a.robot_pose[:2], b.robot_pose[:2]) < 1e-9


def test_seam_properties():
    sim = WorldSim(load_world("narrow-corridor"), seed=0)
    drive(sim, 6.0, 0.01, v=0.2, w=0.0)        # into the corridor
    v, w = sim.robot_velocity
    assert v == pytest.approx(0.2) and w == pytest.approx(0.0, abs=1e-12)
    assert sim.command == (0.2, 0.0)
    assert sim.collisions == 0
    assert 0 < sim.min_clearance <= sim.clearance + 1e-12 < 0.3
