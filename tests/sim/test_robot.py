"""The diff-drive robot: stops at walls at any step size, one collision per bump, limits."""

from __future__ import annotations

import math

import pytest

from sim.robot import DiffDriveRobot, RobotConfig, limit_command, wheel_speeds
from sim.world import Wall, WorldSpec, build_space, world_geometry

WALL_X = 2.0
WALL_T = 0.05
R = RobotConfig().radius_m


def room(*obstacles) -> WorldSpec:
    return WorldSpec("room", (4.0, 2.0), (0.5, 1.0, 0.0), (3.5, 1.5), 0.2, obstacles=obstacles)


def robot_in(spec: WorldSpec, pose=None, config=None) -> DiffDriveRobot:
    return DiffDriveRobot(build_space(world_geometry(spec)), pose or spec.start_pose, config)


def run(robot: DiffDriveRobot, v: float, omega: float, seconds: float, dt: float) -> float:
    """Drive for `seconds`; return the largest x reached."""
    robot.set_command(v, omega)
    most = -math.inf
    for _ in range(round(seconds / dt)):
        robot.step(dt)
        most = max(most, robot.pose[0])
    return most


@pytest.mark.parametrize("dt", [0.001, 0.005, 0.01, 0.02, 0.05])
def test_full_speed_into_a_wall_stops_at_it_and_counts_one_collision(dt):
    robot = robot_in(room(Wall((WALL_X, 0.0), (WALL_X, 2.0), WALL_T)))
    face = WALL_X - WALL_T / 2
    most = run(robot, 1.0, 0.0, 10.0, dt)      # keeps pushing for ~3 s after contact
    # Never through: at most a step's travel of penetration (solver slop 0.5 mm).
    assert most + R <= face + 0.22 * dt + 0.0006
    assert robot.pose[0] + R == pytest.approx(face, abs=0.22 * dt + 0.0006)
    assert robot.collisions == 1
    assert robot.touching
    assert abs(robot.velocity[0]) < 1e-6
    assert robot.min_clearance == pytest.approx(0.0, abs=0.22 * dt + 0.0006)


def test_oblique_contact_slides_along_the_wall_and_counts_once():
    robot = robot_in(room(Wall((WALL_X, 0.0), (WALL_X, 2.0), WALL_T)), pose=(1.0, 0.5, 0.5))
    run(robot, 0.22, 0.0, 15.0, 0.01)
    x, y, _ = robot.pose
    assert x + R == pytest.approx(WALL_X - WALL_T / 2, abs=0.003)
    assert y + R == pytest.approx(2.0, abs=0.003)   # slid up into the corner with the boundary
    assert robot.collisions == 1


def test_each_bump_counts_once():
    robot = robot_in(room(Wall((WALL_X, 0.0), (WALL_X, 2.0), WALL_T)), pose=(1.5, 1.0, 0.0))
    for _ in range(3):
        run(robot, 0.22, 0.0, 4.0, 0.01)     # in, and keep pushing
        run(robot, -0.22, 0.0, 1.0, 0.01)    # back off
    assert robot.collisions == 3


def test_corner_of_two_overlapping_walls_is_one_bump():
    robot = robot_in(room(), pose=(1.0, 1.0, math.radians(135)))
    run(robot, 0.22, 0.0, 10.0, 0.01)
    x, y, _ = robot.pose
    assert x == pytest.approx(R, abs=0.003) and y == pytest.approx(2.0 - R, abs=0.003)
    assert robot.collisions == 1


def test_speed_and_wheel_limits_hold_for_any_command():
    cfg = RobotConfig()
    for v, w in [(1.0, 0.0), (-1.0, 0.0), (0.0, 10.0), (0.0, -10.0), (1.0, 10.0), (-0.3, 2.0),
                 (0.1, 0.2)]:
        lv, lw = limit_command(v, w, cfg)
        assert abs(lv) <= cfg.v_max and abs(lw) <= cfg.omega_max
        assert max(map(abs, wheel_speeds(lv, lw, cfg))) <= cfg.wheel_speed_max + 1e-12
        if v and w:   # scaled together: the curvature is kept
            assert lw / lv == pytest.approx(max(-cfg.omega_max, min(w, cfg.omega_max))
                                            / max(-cfg.v_max, min(v, cfg.v_max)))
    assert limit_command(0.0, 10.0, cfg) == (0.0, cfg.omega_max)    # 2.84 in place is allowed
    assert limit_command(1.0, 0.0, cfg) == (cfg.v_max, 0.0)


def test_acceleration_is_limited_and_speed_settles_at_the_limit():
    robot = robot_in(room(), pose=(1.0, 1.0, 0.0))
    cfg = robot.config
    robot.set_command(1.0, 5.0)
    robot.step(0.01)
    assert robot.drive[0] == pytest.approx(cfg.accel_max * 0.01)
    assert robot.drive[1] == pytest.approx(cfg.angular_accel_max * 0.01)
    robot.set_command(1.0, 0.0)
    run(robot, 1.0, 0.0, 0.5, 0.01)
    assert robot.velocity[0] == pytest.approx(cfg.v_max, abs=1e-9)


def test_odometry_follows_the_unicycle():
    robot = robot_in(room(), pose=(2.0, 1.0, 0.0))
    robot.drive = (0.1, 0.5)               # already at speed: one full circle of radius 0.2 m
    period = 2 * math.pi / 0.5
    run(robot, 0.1, 0.5, period, 0.001)
    x, y, yaw = robot.pose
    assert math.hypot(x - 2.0, y - 1.0) < 0.001
    assert abs(math.remainder(yaw, 2 * math.pi)) < 0.002
    v, w = robot.velocity
    assert (v, w) == (pytest.approx(0.1, abs=1e-6), pytest.approx(0.5, abs=1e-9))


def test_clearance_tracks_the_nearest_surface():
    robot = robot_in(room(Wall((WALL_X, 0.0), (WALL_X, 2.0), WALL_T)), pose=(1.0, 1.0, 0.0))
    assert robot.clearance == pytest.approx(WALL_X - WALL_T / 2 - 1.0 - R)
    robot.set_command(0.2, 0.0)
    for _ in range(300):
        robot.step(0.01)
        x = robot.pose[0]
        expected = min(WALL_X - WALL_T / 2 - x, x, 1.0) - R
        assert robot.clearance == pytest.approx(min(expected, 1.0), abs=1e-9)
    assert robot.min_clearance <= robot.clearance + 1e-12


def test_bad_command_is_an_input_error():
    robot = robot_in(room())
    with pytest.raises(ValueError, match="finite"):
        robot.set_command(math.nan, 0.0)
