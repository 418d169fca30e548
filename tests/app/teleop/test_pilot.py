"""The scripted pilot: reaches goals through the mapping; careful slows, careless cuts corners."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.errors import InputError
from app.teleop.feedback import FeedbackRenderer
from app.teleop.mapping import HandleMapping
from app.teleop.mission import Mission
from app.teleop.pilot import Pilot, PilotConfig, PilotState, path_of, pilot_step
from sim.lidar import Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.robot import RobotConfig, limit_command
from sim.world import Wall, WorldSpec, world_geometry
from sim.world_file import load_world
from sim.world_sim import WorldSim

MAPPING = HandleMapping()
ROBOT = MAPPING.robot
K_ADMITTANCE = 800.0          # N/m: the thesis's admittance stiffness


def fly(world: str, careful: bool, feedback: bool = False, timeout_s: float = 200.0) -> dict:
    """Pilot -> handle -> mapping -> robot at 100 Hz; with feedback, the handle is
    displaced by F / K as an admittance handle would be (a stand-in for the device)."""
    spec = load_world(world)
    sim = WorldSim(spec, seed=0)
    pilot = Pilot(spec, PilotConfig(careful=careful), MAPPING)
    fb = FeedbackRenderer()
    fb.enabled = feedback
    mission = Mission.for_world(spec)
    stamp, t = None, 0.0
    while t < timeout_s and not mission.completed:
        if sim.latest_scan.stamp != stamp:
            stamp = sim.latest_scan.stamp
            fb.update_scan(sim.latest_scan, sim.scan_pose)
        force = fb.force(sim.robot_pose, sim.robot_velocity)
        hx, hy = pilot.wanted_handle(sim.robot_pose, sim.latest_scan, sim.scan_pose)
        sim.set_command(*MAPPING.command(hx + force[0] / K_ADMITTANCE,
                                         hy + force[1] / K_ADMITTANCE))
        sim.step(0.01)
        t += 0.01
        mission.update(t, 0.01, sim.robot_pose, sim.clearance, force, sim.collisions)
    return mission.metrics()


def test_reaches_the_goal_of_the_open_world_straight():
    spec = load_world("open")
    assert len(path_of(spec)) == 2                  # no waypoints: straight to the goal
    out = fly("open", careful=True)
    assert out["completed"] and out["collisions"] == 0
    straight = math.dist(spec.start_pose[:2], spec.goal_position) - spec.goal_radius
    assert out["path_length_m"] == pytest.approx(straight, rel=0.05)
    assert out["completion_time_s"] < 1.2 * straight / ROBOT.v_max


def test_careful_pilot_completes_the_thesis_course_without_collisions():
    out = fly("thesis-course", careful=True)
    assert out["completed"] and out["collisions"] == 0
    assert out["min_clearance_m"] > 0.05


def test_careless_pilot_collides_without_feedback_and_less_with_it():
    without = fly("thesis-course", careful=False)
    with_fb = fly("thesis-course", careful=False, feedback=True)
    assert without["collisions"] >= 1
    assert with_fb["collisions"] < without["collisions"]
    assert with_fb["max_feedback_force_n"] > 1.0


def test_careful_slows_for_an_obstacle_ahead_careless_does_not():
    spec = WorldSpec("t", (6.0, 4.0), (1.0, 2.0, 0.0), (5.5, 2.0), 0.3,
                     obstacles=(Wall((1.5, 1.0), (1.5, 3.0), 0.1),))
    lidar = Lidar(RayCaster(world_geometry(spec), 3.5), LidarConfig(), 0)
    pose = (1.0, 2.0, 0.0)                          # wall face 0.345 m ahead of the disc
    scan = lidar.scan(pose, noise=False)
    path = path_of(spec)
    (v_careful, _), _ = pilot_step(PilotConfig(careful=True), path, PilotState(), pose,
                                   scan, pose, robot=ROBOT)
    (v_careless, _), _ = pilot_step(PilotConfig(careful=False), path, PilotState(), pose,
                                    scan, pose, robot=ROBOT)
    assert v_careless == pytest.approx(ROBOT.v_max)   # cruises at the robot's top speed
    assert 0 < v_careful < 0.7 * v_careless
    # The corridor and the clearance are the robot's: a wider disc is nearer the wall.
    wide = RobotConfig(radius_m=0.2)
    (v_wide, _), _ = pilot_step(PilotConfig(careful=True), path, PilotState(), pose,
                                scan, pose, robot=wide)
    assert v_wide < v_careful


def test_cruise_speed_is_the_robots_unless_given():
    spec = load_world("thesis-course")
    path = path_of(spec)
    pose = (*spec.start_pose[:2], math.atan2(*(path[1] - path[0])[::-1]))  # facing leg 1
    slow = RobotConfig(v_max=0.1)
    (v, _), _ = pilot_step(PilotConfig(careful=False), path, PilotState(), pose, robot=slow)
    assert v == pytest.approx(0.1)
    (v, _), _ = pilot_step(PilotConfig(careful=False, cruise_speed=0.05), path, PilotState(),
                           pose, robot=slow)
    assert v == pytest.approx(0.05)


def test_pure_and_monotone_progress():
    spec = load_world("thesis-course")
    path = path_of(spec)
    cfg = PilotConfig()
    pose = (2.35, 2.0, math.pi / 2)                 # on the second leg
    a = pilot_step(cfg, path, PilotState(), pose, robot=ROBOT)
    b = pilot_step(cfg, path, PilotState(), pose, robot=ROBOT)
    assert a == b and a[1].segment == 1
    # Progress never goes back, even from a pose near the first leg.
    assert pilot_step(cfg, path, PilotState(3), (1.0, 0.7, 0.0), robot=ROBOT)[1].segment >= 3


def test_wanted_handle_asks_for_the_wanted_velocity_within_travel():
    spec = load_world("thesis-course")
    pilot = Pilot(spec, mapping=MAPPING)
    for pose in [(0.6, 0.6, 0.0), (0.6, 0.6, math.pi), (2.3, 3.0, 1.0), (4.2, 2.0, -1.5)]:
        pilot.reset()
        v, w = pilot.wanted_velocity(pose)
        pilot.reset()
        hx, hy = pilot.wanted_handle(pose)
        assert abs(hx) <= MAPPING.travel_x_m and abs(hy) <= MAPPING.travel_y_m
        got = MAPPING.command(hx, hy)
        want = limit_command(v, w, MAPPING.robot)
        np.testing.assert_allclose(got, want, atol=1e-9)


def test_bad_config_is_an_input_error():
    with pytest.raises(InputError, match="lookahead_m"):
        PilotConfig(lookahead_m=0.0)
    with pytest.raises(InputError, match="cruise_speed"):
        PilotConfig(cruise_speed=0.0)
    with pytest.raises(InputError, match="stop_distance_m"):
        PilotConfig(stop_distance_m=1.0, slow_distance_m=0.5)
