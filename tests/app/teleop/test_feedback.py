"""Force feedback from the lidar: zero when clear, monotone head-on, away, limited, smooth."""

from __future__ import annotations

import math

import numpy as np
import pytest

from app.errors import InputError
from app.teleop.feedback import FeedbackConfig, FeedbackRenderer
from sim.lidar import Lidar, LidarConfig
from sim.raycast import RayCaster
from sim.robot import RobotConfig
from sim.world import Cylinder, Wall, WorldSpec, world_geometry
from sim.world_file import load_world
from sim.world_sim import WorldSim, WorldSimConfig

ROBOT = RobotConfig()          # the renderer's default robot
R = ROBOT.radius_m
V_MAX = ROBOT.v_max


def lidar_for(*obstacles, size=(8.0, 8.0), noise=0.0) -> Lidar:
    spec = WorldSpec("t", size, (1.0, 1.0, 0.0), (7.0, 7.0), 0.3, obstacles=obstacles)
    return Lidar(RayCaster(world_geometry(spec), 3.5), LidarConfig(noise_std_m=noise), 0)


def force_at(lidar: Lidar, pose, velocity=(0.0, 0.0), config=None,
             robot: RobotConfig | None = None) -> np.ndarray:
    fb = FeedbackRenderer(config, robot)
    fb.update_scan(lidar.scan(pose, noise=False), pose)
    return fb.force(pose, velocity)


def test_zero_with_no_obstacle_within_the_influence_distance():
    lidar = lidar_for(Cylinder((4.0, 5.0), 0.3))
    d0 = FeedbackConfig().influence_distance_m
    # Centre of the room, 4 m from the walls; the post 0.6 m + d0 away.
    for pose in [(4.0, 4.0 - 0.3 - R - d0 - 0.01, 0.0), (4.0, 3.0, 1.0), (3.0, 4.0, -2.0)]:
        for vel in [(0.0, 0.0), (V_MAX, 0.0), (-V_MAX, 1.0)]:
            assert np.array_equal(force_at(lidar, pose, vel), [0.0, 0.0])


@pytest.mark.parametrize("speed", [0.0, 0.1, V_MAX])
def test_grows_monotonically_approaching_a_wall_head_on(speed):
    face = 6.0 - 0.05
    lidar = lidar_for(Wall((6.0, 1.0), (6.0, 7.0), 0.1))
    xs = np.linspace(face - R - 0.7, face - R - 0.002, 120)
    forces = np.array([force_at(lidar, (x, 4.0, 0.0), (speed, 0.0)) for x in xs])
    mags = np.hypot(forces[:, 0], forces[:, 1])
    assert mags[0] == 0.0                                  # still outside the influence
    assert np.all(np.diff(mags) >= -1e-9)                  # never less when closer
    assert mags[-1] > 3.0                                  # clearly felt near contact
    assert np.all(forces[mags > 0, 0] < 0)                 # pushes the handle back
    assert np.all(np.abs(forces[:, 1]) <= 0.02 * mags + 1e-9)   # straight back, not sideways


def test_clearance_is_from_the_robots_disc():
    # The same centre-to-wall distance is nearer for a wider robot: a larger force.
    lidar = lidar_for(Wall((6.0, 1.0), (6.0, 7.0), 0.1))
    pose = (6.0 - 0.05 - R - 0.3, 4.0, 0.0)
    base = np.hypot(*force_at(lidar, pose))
    wide = np.hypot(*force_at(lidar, pose, robot=RobotConfig(radius_m=R + 0.1)))
    assert 0 < base < wide


@pytest.mark.parametrize("bearing_deg", range(0, 360, 30))
def test_points_away_from_the_obstacle(bearing_deg):
    b = math.radians(bearing_deg)
    robot = np.array([4.0, 4.0])
    centre = robot + (R + 0.25 + 0.2) * np.array([math.cos(b), math.sin(b)])
    lidar = lidar_for(Cylinder(tuple(centre), 0.2))
    for yaw in (0.0, 1.0):
        for speed in (0.0, V_MAX):
            f = force_at(lidar, (4.0, 4.0, yaw), (speed, 0.0))
            towards = np.array([math.cos(b - yaw), math.sin(b - yaw)])   # robot frame
            if bearing_deg not in (90, 270) or speed == 0.0:
                assert np.linalg.norm(f) > 0
            assert f @ towards < 0


def test_never_exceeds_the_limit():
    spec = load_world("thesis-course")
    lidar = Lidar(RayCaster(world_geometry(spec), 3.5), LidarConfig(), 1)
    rng = np.random.default_rng(5)
    strong = FeedbackConfig(spring_gain_n=50.0, spring_max_n=50.0, ttc_max_n=50.0, max_force_n=7.0)
    for _ in range(150):
        pose = (*rng.uniform((0.2, 0.2), (7.8, 5.8)), rng.uniform(-math.pi, math.pi))
        vel = (rng.uniform(-V_MAX, V_MAX), rng.uniform(-ROBOT.omega_max, ROBOT.omega_max))
        for cfg, limit in ((None, 10.0), (strong, 7.0)):
            fb = FeedbackRenderer(cfg)
            fb.update_scan(lidar.scan(pose), pose)
            assert np.linalg.norm(fb.force(pose, vel)) <= limit + 1e-9


def test_continuous_between_scans_while_the_robot_moves():
    """1 kHz force from 5 Hz scans, robot driving at a wall: small steps between scans."""
    spec = WorldSpec("t", (4.0, 3.0), (1.0, 1.5, 0.0), (0.5, 2.5), 0.2,
                     obstacles=(Wall((3.0, 0.5), (3.0, 2.5), 0.1),))
    sim = WorldSim(spec, seed=2, config=WorldSimConfig(physics_dt_s=0.001))
    fb = FeedbackRenderer()
    sim.set_command(V_MAX, 0.3)
    last_stamp, prev, steps, biggest = None, None, [], 0.0
    for _ in range(9000):
        sim.step(0.001)
        if sim.latest_scan.stamp != last_stamp:
            last_stamp = sim.latest_scan.stamp
            fb.update_scan(sim.latest_scan, sim.scan_pose)
            prev = None                             # a new scan may step (noise)
        f = fb.force(sim.robot_pose, sim.robot_velocity)
        biggest = max(biggest, float(np.linalg.norm(f)))
        if prev is not None:
            steps.append(float(np.linalg.norm(f - prev)))
        prev = f
    assert biggest > 3.0                            # the wall was felt
    assert max(steps) < 0.1                         # < 1 % of the range per 1 ms tick


def test_ttc_term_pushes_back_only_when_closing():
    lidar = lidar_for(Cylinder((4.6, 4.0), 0.2))
    pose = (4.0, 4.0, 0.0)       # post 0.6 m ahead: clearance 0.295 m
    still = force_at(lidar, pose, (0.0, 0.0))
    closing = force_at(lidar, pose, (V_MAX, 0.0))
    leaving = force_at(lidar, pose, (-V_MAX, 0.0))
    assert closing[0] < still[0] < 0
    assert leaving[0] == pytest.approx(still[0])     # nothing behind: no TTC term


def test_switchable_off_and_reset():
    lidar = lidar_for(Wall((4.3, 1.0), (4.3, 7.0), 0.1))
    pose = (4.0, 4.0, 0.0)
    fb = FeedbackRenderer()
    fb.update_scan(lidar.scan(pose), pose)
    assert np.linalg.norm(fb.force(pose, (0.1, 0.0))) > 0
    fb.enabled = False
    assert np.array_equal(fb.force(pose, (0.1, 0.0)), [0.0, 0.0])
    assert np.array_equal(FeedbackRenderer(FeedbackConfig(enabled=False)).force(pose, (0, 0)),
                          [0.0, 0.0])
    fb.enabled = True
    fb.reset()
    assert np.array_equal(fb.force(pose, (0.1, 0.0)), [0.0, 0.0])


def test_too_close_returns_count_as_obstacles():
    lidar = lidar_for(Wall((0.0, 1.0), (0.0, 7.0), 0.2))
    pose = (0.1 + R + 0.005, 4.0, 0.0)      # backed against the wall: rear beams read -inf
    scan = lidar.scan(pose, noise=False)
    assert np.isneginf(scan.ranges[180])
    fb = FeedbackRenderer()
    fb.update_scan(scan, pose)
    assert fb.force(pose, (0.0, 0.0))[0] > 0        # pushed forward, away from the wall


def test_bad_config_is_an_input_error():
    with pytest.raises(InputError, match="ttc_hard_s"):
        FeedbackConfig(ttc_hard_s=2.0, ttc_max_s=1.0)
    with pytest.raises(InputError, match="influence_distance_m"):
        FeedbackConfig(influence_distance_m=0.0)
